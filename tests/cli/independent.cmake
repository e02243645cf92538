# The verdict on logs of an independent simulator (tests/independent: NumPy's RK4,
# controllers written as users write them), through the CLI: pytest with Debian's
# python3-numpy and python3-pytest (installed by `make deps`), no lyapcert Python code.
set(_independent_python ${Python3_EXECUTABLE})
if(NOT _independent_python AND EXISTS /usr/bin/python3)
  set(_independent_python /usr/bin/python3)
endif()
if(_independent_python)
  execute_process(COMMAND ${_independent_python} -c "import numpy, pytest"
                  RESULT_VARIABLE _no_independent OUTPUT_QUIET ERROR_QUIET)
endif()
if(NOT _independent_python OR _no_independent)
  message(WARNING "lyapcert: python3 with numpy and pytest missing (python3-numpy, python3-pytest): "
                  "tests/independent is not registered")
else()
  add_test(NAME independent.logs
    COMMAND ${_independent_python} -m pytest -q -p no:cacheprovider
            ${CMAKE_SOURCE_DIR}/tests/independent/test_independent_logs.py
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/independent)
  set_tests_properties(independent.logs PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;LYAPCERT_CLI=$<TARGET_FILE:lyapcert_cli>")
endif()
