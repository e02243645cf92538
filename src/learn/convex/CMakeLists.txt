# The exact convex learner (docs/convex.md), on DSDP 5.8 (Debian libdsdp-dev,
# a C library; its header stays inside this component).
target_sources(lyapcert PRIVATE
  convex.cpp
  epigraph_sdp.cpp)
find_library(LYAPCERT_DSDP_LIBRARY dsdp REQUIRED)
find_path(LYAPCERT_DSDP_INCLUDE_DIR dsdp/dsdp5.h REQUIRED)
target_include_directories(lyapcert SYSTEM PRIVATE ${LYAPCERT_DSDP_INCLUDE_DIR})
target_link_libraries(lyapcert PRIVATE ${LYAPCERT_DSDP_LIBRARY})
