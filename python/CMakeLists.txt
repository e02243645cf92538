# The Python package `lyapcert` (docs/python.md): the pybind11 extension
# `_lyapcert` and the pure-Python layer, laid out in ${CMAKE_BINARY_DIR}/python
# so that `PYTHONPATH=build/python python3 -c "import lyapcert"` works from the
# build tree. Debian's interpreter is the default (its python3-numpy is the
# one `make deps` installs); -DPython3_EXECUTABLE=... picks another.
if(LYAPCERT_SANITIZE OR LYAPCERT_FUZZ)
  # An instrumented extension does not load into an uninstrumented interpreter.
  message(STATUS "lyapcert: the Python package is not built in sanitizer or fuzz builds")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the lyapcert package")
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "lyapcert: the Python package is NOT built: "
                  "${Python3_EXECUTABLE} with its headers and NumPy (python3-dev, python3-numpy) "
                  "and pybind11 (pybind11-dev) are needed; `make deps` installs them. "
                  "-DLYAPCERT_BUILD_PYTHON=OFF silences this.")
  return()
endif()
message(STATUS "lyapcert: Python package for ${Python3_EXECUTABLE} (${Python3_VERSION}), "
               "pybind11 ${pybind11_VERSION}")

# The static library goes into a shared object.
set_target_properties(lyapcert PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(_package_dir ${CMAKE_BINARY_DIR}/python/lyapcert)
pybind11_add_module(_lyapcert NO_EXTRAS bindings.cpp)
target_link_libraries(_lyapcert PRIVATE lyapcert::lyapcert)
target_compile_options(_lyapcert PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(_lyapcert PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_package_dir})

# The pure-Python files, copied (configure_file re-runs when they change).
file(GLOB _python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lyapcert/*.py)
foreach(_source ${_python_sources})
  get_filename_component(_name ${_source} NAME)
  configure_file(${_source} ${_package_dir}/${_name} COPYONLY)
endforeach()

# Installed beside the interpreter's own packages, relative to the prefix:
# <prefix>/lib/python3.X/dist-packages on Debian (on sys.path for the prefix
# /usr/local), site-packages elsewhere.
if(Python3_SITEARCH MATCHES "dist-packages")
  set(_site dist-packages)
else()
  set(_site site-packages)
endif()
set(LYAPCERT_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_site}"
    CACHE STRING "Directory (relative to the prefix) the lyapcert Python package is installed into")
install(TARGETS _lyapcert LIBRARY DESTINATION ${LYAPCERT_PYTHON_INSTALL_DIR}/lyapcert)
install(FILES ${_python_sources} DESTINATION ${LYAPCERT_PYTHON_INSTALL_DIR}/lyapcert)
