# The HTML report and the static figures (docs/report.md).
target_sources(lyapcert PRIVATE
  decimate.cpp
  report.cpp)

# The chart library (Apache ECharts) comes from npm with the committed
# web/package-lock.json; `npm ci` runs once per build tree, at build time, in
# <build>/web (the source tree is never written). An existing node_modules
# (offline builds) can be given instead.
set(LYAPCERT_WEB_MODULES "" CACHE PATH
    "An installed node_modules holding echarts and playwright-core (skips npm ci)")
set(report_web_src ${CMAKE_SOURCE_DIR}/web)
if(LYAPCERT_WEB_MODULES)
  set(report_modules ${LYAPCERT_WEB_MODULES})
  set(report_modules_stamp ${LYAPCERT_WEB_MODULES}/echarts/dist/echarts.min.js)
  set(report_modules_changed ${report_modules_stamp})
else()
  find_program(LYAPCERT_NPM npm)
  if(NOT LYAPCERT_NPM)
    message(FATAL_ERROR "npm not found: the report needs it at build time (Debian packages nodejs npm; `make deps`)")
  endif()
  set(report_web_bin ${CMAKE_BINARY_DIR}/web)
  set(report_modules ${report_web_bin}/node_modules)
  # npm extracts files with a fixed old mtime, so a stamp of our own marks the install.
  set(report_modules_stamp ${report_web_bin}/npm-ci.stamp)
  file(MAKE_DIRECTORY ${report_web_bin})
  add_custom_command(
    OUTPUT ${report_modules_stamp}
    COMMAND ${CMAKE_COMMAND} -E copy ${report_web_src}/package.json ${report_web_src}/package-lock.json
            ${report_web_bin}
    COMMAND ${LYAPCERT_NPM} ci --no-audit --no-fund --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${report_modules_stamp}
    WORKING_DIRECTORY ${report_web_bin}
    DEPENDS ${report_web_src}/package.json ${report_web_src}/package-lock.json
    COMMENT "npm ci in ${report_web_bin} (web/package-lock.json)"
    VERBATIM)
  # What changes the installed modules. The stamp itself is the output of a
  # rule that only lyapcert_web_modules may drive: listed in another target's
  # rule too, the Makefile generator runs npm ci twice at once under -j
  # (ENOTEMPTY on a fresh build tree).
  set(report_modules_changed ${report_web_src}/package-lock.json)
endif()
add_custom_target(lyapcert_web_modules DEPENDS ${report_modules_stamp})
set_property(GLOBAL PROPERTY LYAPCERT_REPORT_NODE_MODULES ${report_modules})

set(report_assets
  echarts.js=${report_modules}/echarts/dist/echarts.min.js
  template.html=${report_web_src}/src/template.html
  report.css=${report_web_src}/src/report.css
  charts.js=${report_web_src}/src/charts.js
  page.js=${report_web_src}/src/page.js
  plots.cjs=${report_web_src}/src/plots.cjs)
set(report_asset_files)
foreach(entry ${report_assets})
  string(REGEX REPLACE "^[^=]*=" "" file ${entry})
  list(APPEND report_asset_files ${file})
endforeach()
list(REMOVE_ITEM report_asset_files ${report_modules}/echarts/dist/echarts.min.js)
set(report_assets_cpp ${CMAKE_BINARY_DIR}/generated/report/report_assets.cpp)
add_custom_command(
  OUTPUT ${report_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${report_assets_cpp} "-DASSETS=${report_assets}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${report_asset_files} ${report_modules_changed} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
          ${CMAKE_SOURCE_DIR}/cmake/embed_bytes.cmake
  COMMENT "Embedding the report page and the chart library"
  VERBATIM)
# The rule lives in this directory while lyapcert is defined at the top: a
# target here runs it first (the GENERATED property is global, CMP0118).
add_custom_target(lyapcert_report_assets DEPENDS ${report_assets_cpp})
add_dependencies(lyapcert_report_assets lyapcert_web_modules)
add_dependencies(lyapcert lyapcert_report_assets)
target_sources(lyapcert PRIVATE ${report_assets_cpp})
