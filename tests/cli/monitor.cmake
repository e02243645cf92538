# The live monitor's dashboard in a real browser (docs/monitor.md): the
# driver replays a loop that loses its damping at t = 120 s (10 x real time)
# with the dashboard on a free loopback port; the node test opens the page in
# Debian's chromium via playwright-core (installed by the report's `npm ci`,
# web/package-lock.json) and waits for certified, then for the alert.
add_executable(monitor_dashboard_driver ${CMAKE_SOURCE_DIR}/src/monitor/tools/dashboard_driver.cpp
  ${CMAKE_SOURCE_DIR}/apps/lyapcert/stop_signal.cpp)
target_link_libraries(monitor_dashboard_driver PRIVATE lyapcert::lyapcert)
target_include_directories(monitor_dashboard_driver PRIVATE ${CMAKE_SOURCE_DIR}/src
  ${CMAKE_SOURCE_DIR}/apps/lyapcert)
add_dependencies(monitor_dashboard_driver lyapcert_web_modules)
get_property(monitor_node_modules GLOBAL PROPERTY LYAPCERT_REPORT_NODE_MODULES)
find_program(LYAPCERT_NODE NAMES node nodejs REQUIRED)
add_test(NAME monitor_browser
  COMMAND ${LYAPCERT_NODE} ${CMAKE_SOURCE_DIR}/web/monitor/monitor_browser_test.cjs
          $<TARGET_FILE:monitor_dashboard_driver> ${CMAKE_CURRENT_BINARY_DIR}/monitor_browser 10)
set_tests_properties(monitor_browser PROPERTIES
  ENVIRONMENT "NODE_PATH=${monitor_node_modules}"
  TIMEOUT 300)
