# The Python package's tests (pytest, Debian's python3-pytest) against the
# build tree's package, the CLI and the suite's logs (python/tests).
if(TARGET _lyapcert)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest"
                  RESULT_VARIABLE _no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_no_pytest)
    message(WARNING "lyapcert: pytest missing for ${Python3_EXECUTABLE} (python3-pytest): "
                    "the Python tests are not registered")
  else()
    file(GLOB _python_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/python/tests/test_*.py)
    foreach(_file ${_python_tests})
      get_filename_component(_name ${_file} NAME_WE)
      string(REGEX REPLACE "^test_" "" _name ${_name})
      add_test(NAME python.${_name}
        COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${_file}
        WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/python/tests)
      set_tests_properties(python.${_name} PROPERTIES TIMEOUT 900
        ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;LYAPCERT_CLI=$<TARGET_FILE:lyapcert_cli>;LYAPCERT_SUITE=${CMAKE_SOURCE_DIR}/tests/data/suite")
    endforeach()
  endif()
  # The installed package (install.cmake's scratch prefix) imports from there.
  set(_site ${CMAKE_BINARY_DIR}/install-test/prefix/${LYAPCERT_PYTHON_INSTALL_DIR})
  add_test(NAME install.python_import
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${_site} PYTHONDONTWRITEBYTECODE=1
            ${Python3_EXECUTABLE} -c
            "import lyapcert; assert lyapcert.__file__.startswith('${_site}/'), lyapcert.__file__; print(lyapcert.__version__)")
  set_tests_properties(install.python_import PROPERTIES FIXTURES_REQUIRED installed)
endif()
