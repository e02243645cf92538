target_sources(lyapcert PRIVATE
  error.cpp
  csv.cpp
  dataset.cpp
  differentiate.cpp
  sha256.cpp)
