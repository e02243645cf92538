target_sources(lyapcert PRIVATE
  scaling.cpp
  mlp.cpp
  objectives.cpp
  learn.cpp)
