target_sources(lyapcert PRIVATE
  error.cpp
  csv.cpp
  csv_format.cpp
  dataset.cpp
  differentiate.cpp
  sha256.cpp
  load_log.cpp
  ulog.cpp
  ulog_reader.cpp
  ulog_summary.cpp)
# SHA-256 of input files: OpenSSL's libcrypto (Debian libssl-dev). Private,
# but a static lyapcert carries it into its consumers' link: the package
# config finds it again (cmake/lyapcertConfig.cmake.in).
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
target_link_libraries(lyapcert PRIVATE OpenSSL::Crypto)
