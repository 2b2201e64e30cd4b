# SUNDIALS CVODE behind sim::ReferenceIntegrator (the only sources that include SUNDIALS).
target_sources(hydrosteer PRIVATE cvode_integrator.cpp)
