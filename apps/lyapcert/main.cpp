// lyapcert command-line tool: a thin client of the public API.
#include <iostream>

#include "lyapcert/version.h"

int main() {
  std::cout << "lyapcert " << lyapcert::kVersion << "\n";
  return 0;
}
