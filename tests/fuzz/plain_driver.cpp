// A plain driver for the fuzz targets, used where libFuzzer is not available (no clang runtime):
// it takes libFuzzer's command line (-runs=N, -seed=S, other -flags ignored, then corpus folders
// or files), runs every corpus input, then N mutations of them (byte flips, inserts, erasures,
// copies, truncations and JSON/G-code tokens; xorshift64 from the seed, so a run is repeatable)
// and prints "executed <n> inputs". A crash or sanitizer report ends it with a failure as under
// libFuzzer; the input being run is written to ./fuzz-current-input first.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

struct Rng {
  uint64_t s;
  uint64_t next() {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;
    return s;
  }
  size_t below(size_t n) { return n ? static_cast<size_t>(next() % n) : 0; }
};

std::vector<uint8_t> read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const char* const kTokens[] = {
    "{",    "}",     "[",       "]",  "\"",  ",",          ":",           "null",      "true", "1e999",
    "-1",   "0",     "1e308",   "-0", "NaN", "\"format\"", "\"version\"", "\"bands\"", "G1 ",  "X",
    "M2\n", "!MC1;", "Z1,2,3;", "(",  ")",   ";",          "\n",          "4294967296"};

void mutate(std::vector<uint8_t>& d, Rng& rng, size_t max_len) {
  const int n = 1 + static_cast<int>(rng.below(4));
  for (int k = 0; k < n; ++k) {
    switch (rng.below(6)) {
      case 0:  // flip a byte
        if (!d.empty()) d[rng.below(d.size())] ^= static_cast<uint8_t>(1u << rng.below(8));
        break;
      case 1:  // insert a random byte
        d.insert(d.begin() + static_cast<std::ptrdiff_t>(rng.below(d.size() + 1)),
                 static_cast<uint8_t>(rng.next()));
        break;
      case 2:  // erase a range
        if (!d.empty()) {
          const size_t at = rng.below(d.size()), len = 1 + rng.below(std::min<size_t>(16, d.size() - at));
          d.erase(d.begin() + static_cast<std::ptrdiff_t>(at),
                  d.begin() + static_cast<std::ptrdiff_t>(at + len));
        }
        break;
      case 3:  // copy a range elsewhere
        if (!d.empty()) {
          const size_t at = rng.below(d.size()), len = 1 + rng.below(std::min<size_t>(64, d.size() - at));
          const std::vector<uint8_t> part(d.begin() + static_cast<std::ptrdiff_t>(at),
                                          d.begin() + static_cast<std::ptrdiff_t>(at + len));
          d.insert(d.begin() + static_cast<std::ptrdiff_t>(rng.below(d.size() + 1)), part.begin(),
                   part.end());
        }
        break;
      case 4:  // truncate
        d.resize(rng.below(d.size() + 1));
        break;
      default: {  // a token
        const char* t = kTokens[rng.below(std::size(kTokens))];
        d.insert(d.begin() + static_cast<std::ptrdiff_t>(rng.below(d.size() + 1)), t, t + std::strlen(t));
      }
    }
  }
  if (d.size() > max_len) d.resize(max_len);
}

void run_one(const std::vector<uint8_t>& d) {
  {
    std::ofstream out("fuzz-current-input", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(d.data()), static_cast<std::streamsize>(d.size()));
  }
  LLVMFuzzerTestOneInput(d.data(), d.size());
}

}  // namespace

int main(int argc, char** argv) {
  long runs = 1000;
  uint64_t seed = 1;
  size_t max_len = 4096;
  std::vector<std::vector<uint8_t>> corpus;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("-runs=", 0) == 0) {
      runs = std::stol(a.substr(6));
    } else if (a.rfind("-seed=", 0) == 0) {
      seed = std::stoull(a.substr(6));
    } else if (a.rfind("-max_len=", 0) == 0) {
      max_len = std::stoul(a.substr(9));
    } else if (!a.empty() && a[0] == '-') {
      continue;  // other libFuzzer flags
    } else if (std::filesystem::is_directory(a)) {
      for (const auto& e : std::filesystem::directory_iterator(a))
        if (e.is_regular_file()) corpus.push_back(read_all(e.path()));
    } else {
      corpus.push_back(read_all(a));
    }
  }
  if (corpus.empty()) corpus.emplace_back();
  long executed = 0;
  for (const auto& c : corpus) run_one(c), ++executed;
  Rng rng{seed * 0x9E3779B97F4A7C15ULL + 1};
  for (long k = 0; k < runs; ++k) {
    std::vector<uint8_t> d = corpus[rng.below(corpus.size())];
    mutate(d, rng, max_len);
    run_one(d);
    ++executed;
  }
  std::remove("fuzz-current-input");
  std::printf("executed %ld inputs (%zu from the corpus)\n", executed, corpus.size());
  return 0;
}
