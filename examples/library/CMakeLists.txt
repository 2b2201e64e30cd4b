# A downstream project: the README's library example, built against an installed hydrosteer
# (tests/consumer/run.sh builds and runs it, and compares its output with the README).
cmake_minimum_required(VERSION 3.25)
project(my_rig LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(hydrosteer REQUIRED COMPONENTS control sim)
add_executable(my_rig main.cpp)
target_link_libraries(my_rig PRIVATE hydrosteer::control hydrosteer::sim)
