# The Python module `hydrosteer` (docs/python.md): the package hydrosteer/__init__.py and its
# C++ extension _hydrosteer (module.cpp, pybind11), assembled in <build>/python/hydrosteer/ so
# that `PYTHONPATH=<build>/python /usr/bin/python3 -c 'import hydrosteer'` works in the build
# tree, and installed to <prefix>/lib/python3.X/dist-packages/hydrosteer/: the directory Debian's
# /usr/bin/python3 searches under /usr/local (the default prefix) and under /usr alike, so an
# installed module imports without PYTHONPATH. Debian's interpreter explicitly: the python3 first on PATH may be another
# one, without numpy.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)  # Python3_FOUND: pybind11 uses FindPython3's

set(HYDROSTEER_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python/hydrosteer)
set(HYDROSTEER_PYTHON_INSTALL_DIR
    lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages/hydrosteer)

# NO_EXTRAS: no link-time optimisation (it doubled the link time; the module only calls into
# the static libraries) and no stripping.
pybind11_add_module(hydrosteer_python MODULE NO_EXTRAS module.cpp)
target_link_libraries(hydrosteer_python PRIVATE hydrosteer::app hydrosteer_warnings)
set_target_properties(hydrosteer_python PROPERTIES OUTPUT_NAME _hydrosteer
                      LIBRARY_OUTPUT_DIRECTORY ${HYDROSTEER_PYTHON_BUILD_DIR})
# The pure-Python part is a symlink in the build tree (edits need no rebuild), a copy installed.
file(MAKE_DIRECTORY ${HYDROSTEER_PYTHON_BUILD_DIR})
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/hydrosteer/__init__.py
     ${HYDROSTEER_PYTHON_BUILD_DIR}/__init__.py SYMBOLIC)
install(TARGETS hydrosteer_python LIBRARY DESTINATION ${HYDROSTEER_PYTHON_INSTALL_DIR})
install(FILES hydrosteer/__init__.py DESTINATION ${HYDROSTEER_PYTHON_INSTALL_DIR})
