target_sources(lyapcert PRIVATE
  certify.cpp
  certificate.cpp
  reverify.cpp
  digest.cpp
  json_read.cpp)
