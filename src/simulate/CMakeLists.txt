target_sources(lyapcert PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/simulate.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/suite.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/fixtures.cpp)
