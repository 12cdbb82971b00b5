// The random streams of the Monte Carlo engines (header-only): xoshiro256++ (Blackman & Vigna 2018)
// seeded by SplitMix64 (Steele, Lea & Flood 2014).
//
// Contract
//   Rng(seed, stream) is the stream-th independent generator of a run with seed `seed`; a Monte Carlo
//   run traces its work in fixed blocks (optics/mc.h: 16384 photons, granular/vpt.h: 4096), block k
//   from Rng(seed, k), and merges the block tallies in block order, so that its result depends only on
//   the seed and the problem size, never on the thread count (docs/conventions.md, "Randomness and
//   threads"). uniform() is in the open interval (0, 1) (never 0, so -log(u) is finite; never 1).
//   unit_azimuth(rng, c, s): cos and sin of a uniform azimuth, by rejection from the unit disk (no
//   trigonometry). mean_stderr(sum, sum2, n): the standard error of the mean of n samples from their sum
//   and sum of squares (sample standard deviation / sqrt(n); 0 for n <= 1). No errors.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace appfab::optics {

inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t st = seed ^ (0xd1b54a32d192ed03ULL * (stream + 1));
    for (auto& v : s_) v = splitmix64(st);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  // Uniform in (0, 1): never 0 (log) and never 1.
  double uniform() { return (double(next() >> 11) + 0.5) * 0x1.0p-53; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

inline void unit_azimuth(Rng& rng, double& c, double& s) {
  double a, b, r2;
  do {
    a = 2 * rng.uniform() - 1;
    b = 2 * rng.uniform() - 1;
    r2 = a * a + b * b;
  } while (r2 > 1 || r2 < 1e-300);
  c = (a * a - b * b) / r2;
  s = 2 * a * b / r2;
}

inline double mean_stderr(double sum, double sum2, double n) {
  const double mean = sum / n;
  const double var = std::max(0.0, sum2 / n - mean * mean);
  return n > 1 ? std::sqrt(var / (n - 1)) : 0.0;
}

}  // namespace appfab::optics
