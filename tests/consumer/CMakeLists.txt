# A downstream project built against an installed hydrosteer (tests/consumer/run.sh drives it).
# CONSUMER_COMPONENTS=control;sim: the real-time side only -- it must find and link nothing but
# hydrosteer::{model,control,sim}, Eigen and fmt. CONSUMER_COMPONENTS=rt;hil;comedi: the
# real-time runtime with its link and DAQ backend (adds threads, libsodium, comedilib). Empty: find_package(hydrosteer) with
# everything, linking hydrosteer::hydrosteer (the full export).
cmake_minimum_required(VERSION 3.25)
project(hydrosteer_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CONSUMER_COMPONENTS "" CACHE STRING "components to ask find_package(hydrosteer) for")

if(CONSUMER_COMPONENTS)
  find_package(hydrosteer REQUIRED COMPONENTS ${CONSUMER_COMPONENTS})
  foreach(heavy SUNDIALS::cvode_shared TBB::tbb NLopt::nlopt PkgConfig::MATIO
                tomlplusplus::tomlplusplus SQLite::SQLite3 hydrosteer::cvode hydrosteer::analysis
                hydrosteer::io)
    if(TARGET ${heavy})
      message(FATAL_ERROR "find_package(hydrosteer COMPONENTS ${CONSUMER_COMPONENTS}) "
                          "brought in ${heavy}")
    endif()
  endforeach()
  if("rt" IN_LIST CONSUMER_COMPONENTS)
    add_executable(consumer rt_consumer.cpp)
    target_link_libraries(consumer PRIVATE hydrosteer::rt hydrosteer::hil hydrosteer::comedi)
  else()
    add_executable(consumer control_sim_consumer.cpp)
    target_link_libraries(consumer PRIVATE hydrosteer::control hydrosteer::sim)
  endif()
else()
  find_package(hydrosteer REQUIRED)
  add_executable(consumer full_consumer.cpp)
  target_link_libraries(consumer PRIVATE hydrosteer::hydrosteer)
endif()
