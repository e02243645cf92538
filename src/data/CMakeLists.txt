target_sources(lyapcert PRIVATE
  error.cpp)
