# The HTML report in a real browser (docs/report.md): report_fixture writes a
# certified one-axis report and a not-certified three-axis one, and the
# browser test opens both from file:// in Debian's chromium via
# playwright-core (installed by `npm ci` with the chart library).
add_executable(report_fixture ${CMAKE_CURRENT_LIST_DIR}/report_fixture.cpp)
target_link_libraries(report_fixture PRIVATE lyapcert::lyapcert nlohmann_json::nlohmann_json)
add_dependencies(report_fixture lyapcert_web_modules)
get_property(report_node_modules GLOBAL PROPERTY LYAPCERT_REPORT_NODE_MODULES)
find_program(LYAPCERT_NODE NAMES node nodejs REQUIRED)
set(report_out ${CMAKE_CURRENT_BINARY_DIR}/report)
add_test(NAME report_fixture COMMAND report_fixture ${report_out})
set_tests_properties(report_fixture PROPERTIES FIXTURES_SETUP report_files TIMEOUT 600)
add_test(NAME report_browser
  COMMAND ${LYAPCERT_NODE} ${CMAKE_SOURCE_DIR}/web/test/report_browser_test.cjs
          ${report_out}/demo.html ${report_out}/demo.json
          ${report_out}/multi.html ${report_out}/multi.json
          ${report_out}/witness.html ${report_out}/witness.json
          ${report_out}/rejected.html ${report_out}/rejected.json)
set_tests_properties(report_browser PROPERTIES
  FIXTURES_REQUIRED report_files
  ENVIRONMENT "NODE_PATH=${report_node_modules}"
  TIMEOUT 300)
