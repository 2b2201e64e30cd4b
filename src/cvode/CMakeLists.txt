# hydrosteer::cvode: SUNDIALS CVODE behind sim::ReferenceIntegrator (the only sources that
# include SUNDIALS, linked PRIVATE so it reaches only the programs that link this component).
hydrosteer_add_component(cvode cvode_integrator.cpp)
target_link_libraries(hydrosteer_cvode PUBLIC hydrosteer_sim
  PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunmatrixdense_shared)
