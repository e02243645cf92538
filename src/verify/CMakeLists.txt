target_sources(lyapcert PRIVATE
  verdict.cpp)
