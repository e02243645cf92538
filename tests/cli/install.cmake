# Installs the package into a scratch prefix and builds an outside project against it.
set(_prefix ${CMAKE_BINARY_DIR}/install-test/prefix)
set(_build ${CMAKE_BINARY_DIR}/install-test/build)
add_test(NAME install.package
  COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${_prefix})
add_test(NAME install.consumer_configure
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_SOURCE_DIR}/tests/install -B ${_build}
          -DCMAKE_PREFIX_PATH=${_prefix} -DCMAKE_BUILD_TYPE=Release)
add_test(NAME install.consumer_build COMMAND ${CMAKE_COMMAND} --build ${_build})
add_test(NAME install.consumer_run COMMAND ${_build}/consumer)
set_tests_properties(install.package PROPERTIES FIXTURES_SETUP installed)
set_tests_properties(install.consumer_configure PROPERTIES FIXTURES_REQUIRED installed FIXTURES_SETUP consumer_configured)
set_tests_properties(install.consumer_build PROPERTIES FIXTURES_REQUIRED consumer_configured FIXTURES_SETUP consumer_built)
set_tests_properties(install.consumer_run PROPERTIES FIXTURES_REQUIRED consumer_built)
