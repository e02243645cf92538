# The exact convex learner (docs/convex.md), on DSDP 5.8 (Debian libdsdp-dev,
# a C library; its header stays inside this component).
target_sources(lyapcert PRIVATE
  convex.cpp
  epigraph_sdp.cpp)
find_library(LYAPCERT_DSDP_LIBRARY dsdp REQUIRED)
find_path(LYAPCERT_DSDP_INCLUDE_DIR dsdp/dsdp5.h REQUIRED)
target_include_directories(lyapcert SYSTEM PRIVATE ${LYAPCERT_DSDP_INCLUDE_DIR})
target_link_libraries(lyapcert PRIVATE ${LYAPCERT_DSDP_LIBRARY})

# DSDP's dense LAPACK calls are on matrices of at most 79 × 79. On Debian,
# libblas.so.3/liblapack.so.3 are alternatives that usually resolve to
# OpenBLAS, whose worker threads start when the library loads and spin in
# sched_yield for their first ~0.1 s whatever openblas_set_num_threads says:
# a 10⁵-sample `certify --threads 1` then burns two cores (docs/performance.md).
# Where Debian's reference BLAS/LAPACK (libblas3, liblapack3) are installed,
# executables load them instead: linked by path ahead of DSDP and found first
# through the run path, they also satisfy DSDP's own dependency by soname.
set(_reference_blas /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/blas/libblas.so.3)
set(_reference_lapack /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/lapack/liblapack.so.3)
if(CMAKE_LIBRARY_ARCHITECTURE AND EXISTS ${_reference_blas} AND EXISTS ${_reference_lapack})
  get_filename_component(_blas_dir ${_reference_blas} DIRECTORY)
  get_filename_component(_lapack_dir ${_reference_lapack} DIRECTORY)
  target_link_libraries(lyapcert PRIVATE "-Wl,--push-state,--no-as-needed" ${_reference_lapack}
                        ${_reference_blas} "-Wl,--pop-state")
  target_link_options(lyapcert INTERFACE "LINKER:-rpath,${_lapack_dir}:${_blas_dir}")
  message(STATUS "lyapcert: DSDP on the reference BLAS/LAPACK (${_blas_dir})")
endif()
