// A main for a libFuzzer harness in an ordinary (non-fuzzing) build: runs the harness on each
// file named on the command line and on deterministic variants of it (every flag byte, bytes
// replaced at spread positions, truncations), so that the plain test suite runs the harness
// and its seeds (ctest fuzz_shard_parts_replay). Exit 0 when every call returned; a harness
// failure aborts (std::terminate).
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

extern "C" int LLVMFuzzerInitialize(int*, char***);
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size);

namespace {

void One(const std::string& s) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

}  // namespace

int main(int argc, char** argv) {
  LLVMFuzzerInitialize(&argc, &argv);
  long runs = 0;
  for (int a = 1; a < argc; ++a) {
    std::ifstream in(argv[a], std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "fuzz replay: cannot read %s\n", argv[a]);
      return 1;
    }
    const std::string seed((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (seed.empty()) continue;
    for (int flags = 0; flags < 8; ++flags, ++runs) {
      std::string s = seed;
      s[0] = static_cast<char>(flags);
      One(s);
    }
    const char repl[] = {'\0', '-', '9', '"', '[', '}', '/', '\n'};
    for (size_t i = 0; i < 60; ++i, ++runs) {
      std::string s = seed;
      const size_t at = 1 + (i * 7919) % (s.size() - 1 ? s.size() - 1 : 1);
      if (at < s.size()) s[at] = repl[i % sizeof(repl)];
      One(s);
    }
    for (size_t cut = 1; cut < seed.size(); cut += 1 + seed.size() / 40, ++runs)
      One(seed.substr(0, cut));
  }
  std::printf("fuzz replay: %ld runs\n", runs);
  return 0;
}
