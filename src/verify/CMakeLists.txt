target_sources(lyapcert PRIVATE
  verdict.cpp
  verify.cpp
  statistics.cpp)
