# hydrosteer::model: parameters, plant physics, design model. Needs Eigen and fmt only.
# It also carries the build's version stamp (hydrosteer/version.hpp), regenerated at every build
# by hydrosteer_version_stamp; the file is rewritten only when the commit changes.
set(HYDROSTEER_VERSION_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/version_stamp.cpp)
add_custom_target(hydrosteer_version_stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${HYDROSTEER_VERSION_SOURCE}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${HYDROSTEER_VERSION_SOURCE}
  COMMENT "Stamping the hydrosteer version and git commit"
  VERBATIM)
hydrosteer_add_component(model parameters.cpp plant.cpp design_model.cpp feasibility.cpp
                         key_suggestion.cpp
                         ${HYDROSTEER_VERSION_SOURCE})
add_dependencies(hydrosteer_model hydrosteer_version_stamp)
target_link_libraries(hydrosteer_model PUBLIC Eigen3::Eigen fmt::fmt)
