// HDR assembly throughput: 1600×1200 16-bit frames, 6 exposures (docs/capture_validation.md §4).
#include <benchmark/benchmark.h>

#include <random>

#include "appfab/capture/hdr.h"

namespace {

void BM_AssembleHdr(benchmark::State& state) {
  const int w = 1600, h = 1200, n = static_cast<int>(state.range(0));
  const bool with_dark = state.range(1) != 0;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> rate(0, 2e6);
  std::vector<double> r(static_cast<std::size_t>(w) * h);
  for (auto& v : r) v = rate(rng);
  std::vector<appfab::camera::Frame> frames, darks;
  double t = 100;
  for (int i = 0; i < n; ++i, t *= 4) {
    appfab::camera::Frame f;
    f.pixels = appfab::Image16(w, h, 1);
    f.bit_depth = 16;
    f.exposure_us = t;
    for (std::size_t p = 0; p < r.size(); ++p)
      f.pixels.data[p] = static_cast<std::uint16_t>(std::min(65535.0, r[p] * t * 1e-6));
    appfab::camera::Frame d = f;
    for (auto& v : d.pixels.data) v = 10;
    frames.push_back(std::move(f));
    darks.push_back(std::move(d));
  }
  appfab::capture::HdrOptions o;
  o.electrons_per_dn = 1;
  o.read_noise_dn = 2;
  for (auto _ : state) {
    auto hdr = with_dark ? appfab::capture::assemble_hdr(frames, o, darks)
                         : appfab::capture::assemble_hdr(frames, o);
    benchmark::DoNotOptimize(hdr.rate_dn_per_s.data.data());
  }
  state.SetItemsProcessed(state.iterations() * w * h * n);
  state.SetBytesProcessed(state.iterations() * w * h * n * 2);
  state.counters["hdr_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AssembleHdr)->Args({6, 0})->Args({6, 1})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
