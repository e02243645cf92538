// Without libFuzzer (g++, or clang without libclang-rt): runs a fuzz target
// once over each file given, or over each file of each directory given, as
// libFuzzer does with a corpus. `make test` uses it so every build checks the
// corpus; `make fuzz` builds the targets with libFuzzer instead.
//
// `--mutate N` first: also N seeded mutations of the corpus (bytes flipped,
// inserted, deleted, chunks duplicated, digits and delimiters swapped in,
// two inputs spliced) — a short, bounded, deterministic fuzz run that every
// build makes; libFuzzer's coverage-guided runs go further (`make fuzz`).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

using Bytes = std::vector<char>;

Bytes ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void Run(const Bytes& bytes) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

// One random edit of `input`, the kinds a hostile or broken writer makes.
Bytes Mutate(Bytes input, const std::vector<Bytes>& corpus, std::mt19937_64& rng) {
  static constexpr char kInteresting[] = "0123456789.,;\t\n\r\"-+eE nainf\xff";
  const auto pick = [&](std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(rng() % n); };
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    const std::size_t at = pick(input.size() + 1);
    switch (rng() % 6) {
      case 0:  // flip a bit
        if (!input.empty()) input[pick(input.size())] ^= static_cast<char>(1u << (rng() % 8));
        break;
      case 1:  // insert a character that matters to a parser
        input.insert(input.begin() + static_cast<std::ptrdiff_t>(at),
                     kInteresting[pick(sizeof kInteresting - 1)]);
        break;
      case 2:  // delete a run
        if (at < input.size()) {
          const std::size_t n = std::min(input.size() - at, 1 + pick(16));
          input.erase(input.begin() + static_cast<std::ptrdiff_t>(at),
                      input.begin() + static_cast<std::ptrdiff_t>(at + n));
        }
        break;
      case 3:  // duplicate a chunk (long lines, repeated rows)
        if (at < input.size()) {
          const std::size_t n = std::min(input.size() - at, 1 + pick(256));
          const Bytes chunk(input.begin() + static_cast<std::ptrdiff_t>(at),
                            input.begin() + static_cast<std::ptrdiff_t>(at + n));
          input.insert(input.begin() + static_cast<std::ptrdiff_t>(at), chunk.begin(), chunk.end());
        }
        break;
      case 4:  // overwrite a byte
        if (!input.empty()) input[pick(input.size())] = kInteresting[pick(sizeof kInteresting - 1)];
        break;
      default: {  // splice: this input's head, another's tail
        const Bytes& other = corpus[pick(corpus.size())];
        const std::size_t from = pick(other.size() + 1);
        input.resize(at);
        input.insert(input.end(), other.begin() + static_cast<std::ptrdiff_t>(from), other.end());
        break;
      }
    }
  }
  return input;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  long mutations = 0;
  int first = 1;
  if (argc > 2 && std::string(argv[1]) == "--mutate") {
    mutations = std::strtol(argv[2], nullptr, 10);
    first = 3;
  }
  std::vector<fs::path> files;
  for (int i = first; i < argc; ++i) {
    const fs::path p = argv[i];
    if (fs::is_directory(p)) {
      std::vector<fs::path> here;
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file()) here.push_back(e.path());
      std::sort(here.begin(), here.end());
      files.insert(files.end(), here.begin(), here.end());
    } else {
      files.push_back(p);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: %s [--mutate N] CORPUS_DIR_OR_FILE...\n", argv[0]);
    return 2;
  }
  std::vector<Bytes> corpus;
  for (const fs::path& f : files) {
    corpus.push_back(ReadFile(f));
    std::printf("%s (%zu bytes)\n", f.c_str(), corpus.back().size());
    std::fflush(stdout);
    Run(corpus.back());
  }
  std::mt19937_64 rng(20261218);  // fixed: the same run on every machine
  for (long i = 0; i < mutations; ++i) {
    const Bytes input = Mutate(corpus[static_cast<std::size_t>(i) % corpus.size()], corpus, rng);
    Run(input);
  }
  std::printf("%zu inputs and %ld mutations, no finding\n", corpus.size(), mutations);
  return 0;
}
