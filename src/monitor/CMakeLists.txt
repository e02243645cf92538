# Live monitoring (docs/monitor.md): streaming rows, sliding window,
# warm-started re-certification, alerts, and the embedded dashboard.
target_sources(lyapcert PRIVATE
  alert.cpp
  dashboard.cpp
  monitor.cpp
  recertify.cpp
  row_parser.cpp
  source.cpp
  ulog_source.cpp
  window.cpp)

# The dashboard page is embedded in the binary: its files become a generated
# C++ source at build time (no file is read at run time, nothing is fetched).
set(monitor_assets index.html app.js style.css)
set(monitor_asset_files)
foreach(asset ${monitor_assets})
  list(APPEND monitor_asset_files ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/${asset})
endforeach()
set(monitor_assets_cpp ${CMAKE_BINARY_DIR}/generated/monitor/monitor_assets.cpp)
add_custom_command(
  OUTPUT ${monitor_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${monitor_assets_cpp}
          -DASSET_DIR=${CMAKE_CURRENT_SOURCE_DIR}/dashboard "-DASSETS=${monitor_assets}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${monitor_asset_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
          ${CMAKE_SOURCE_DIR}/cmake/embed_bytes.cmake
  COMMENT "Embedding the monitor dashboard page"
  VERBATIM)
# The rule lives in this directory while lyapcert is defined at the top: a
# target here runs it first (the GENERATED property is global, CMP0118).
add_custom_target(lyapcert_monitor_assets DEPENDS ${monitor_assets_cpp})
add_dependencies(lyapcert lyapcert_monitor_assets)
target_sources(lyapcert PRIVATE ${monitor_assets_cpp})

# cpp-httplib (Debian's build is a compiled library; its header must see the
# same feature macros it was built with). Only dashboard.cpp includes it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LYAPCERT_HTTPLIB REQUIRED cpp-httplib)
set_source_files_properties(dashboard.cpp PROPERTIES
  COMPILE_OPTIONS "${LYAPCERT_HTTPLIB_CFLAGS}")
# Linked by name so the exported (static) target needs no imported target.
target_link_libraries(lyapcert PRIVATE ${LYAPCERT_HTTPLIB_LIBRARIES})
