target_sources(lyapcert PRIVATE
  verdict.cpp
  verify.cpp
  input_model.cpp
  statistics.cpp)
