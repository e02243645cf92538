target_sources(lyapcert PRIVATE
  certify.cpp
  certificate.cpp
  reverify.cpp
  summary.cpp
  digest.cpp
  signature.cpp
  json_read.cpp)
