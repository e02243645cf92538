// Regenerates the CSV fixtures of tests/data/suite/ from src/simulate/fixtures.cpp:
//   make_fixtures [directory]   (default: tests/data/suite under the source tree)
#include <exception>
#include <iostream>
#include <string>

#include "simulate/fixtures.h"

int main(int argc, char** argv) {
  if (argc > 2) {
    std::cerr << "usage: make_fixtures [directory]\n";
    return 2;
  }
  const std::string directory = argc == 2 ? argv[1] : LYAPCERT_FIXTURE_DIR;
  try {
    lyapcert::internal::WriteFixtures(directory);
  } catch (const std::exception& error) {
    std::cerr << "make_fixtures: " << error.what() << '\n';
    return 2;
  }
  std::cout << "fixtures written to " << directory << '\n';
  return 0;
}
