// Writes the ULog test files into a directory (a CTest fixture):
//   make_ulog_files DIR   -> features.ulg, altitude.ulg, altitude.csv and
//                            malformed files (truncated, wrong magic, ...)
//   make_ulog_files --corpus DIR -> the fuzz target's seeds (tests/fuzz/corpus/ulog)
#include <filesystem>
#include <fstream>
#include <iostream>

#include "ulog/ulog_files.h"

namespace {

void Write(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

int main(int argc, char** argv) {
  const bool corpus = argc == 3 && std::string(argv[1]) == "--corpus";
  if (argc != 2 && !corpus) {
    std::cerr << "usage: make_ulog_files [--corpus] DIR\n";
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[argc - 1];
    std::filesystem::create_directories(dir);
    const std::string features = lyapcert::test::FeaturesLog();
    if (corpus) {
      const std::string small = lyapcert::test::SmallLog();
      Write(dir / "features.ulg", features);
      Write(dir / "small.ulg", small);
      Write(dir / "small_cut.ulg", small.substr(0, small.size() - 20));
      Write(dir / "header_only.ulg", features.substr(0, 16));
      return 0;
    }
    Write(dir / "features.ulg", features);
    std::string csv;
    Write(dir / "altitude.ulg", lyapcert::test::AltitudeLog(&csv));
    Write(dir / "altitude.csv", csv);
    Write(dir / "truncated_header.ulg", features.substr(0, 10));
    Write(dir / "truncated.ulg", features.substr(0, features.size() / 2 + 7));
    std::string magic = features;
    magic[3] = 'X';
    Write(dir / "bad_magic.ulg", magic);
    std::string version = features;
    version[7] = 9;
    Write(dir / "bad_version.ulg", version);
  } catch (const std::exception& e) {
    std::cerr << "make_ulog_files: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
