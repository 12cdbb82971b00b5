// Drop-cutter throughput on a 100 x 100 mm lens height map at 0.05 mm (2000 x 2000 samples), the
// planner's reference case (OpenCAMLib: ~2,000 toolpoints/s per core with a 1 mm ball, ~850 with a
// 30-degree V-bit, on a 100k-triangle mesh of that lens).
//   bench_cam --benchmark_filter=Line   raster lines (the planner's path), toolpoints/s = items/s
//   bench_cam --benchmark_filter=TipAt  single toolpoints at arbitrary positions (adaptive refinement)
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "appfab/cam/dropcutter.h"

namespace {

using appfab::HeightMap;
using appfab::cam::DropCutter;
using appfab::cam::parse_tool;

const HeightMap& lens_map() {
  static const HeightMap m = [] {
    const int n = 2000;
    const double p = 0.05;
    HeightMap h(n, n, p, -50, -50);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = h.x_mm(i), y = h.y_mm(j), r2 = x * x + y * y;
        // A 10 mm dome with 2 mm facet-like ripples: a lens-sized smooth relief.
        h.at(i, j) =
            static_cast<float>(5 + 10 * std::exp(-r2 / 2500) + 1.0 * std::sin(x * 0.8) * std::cos(y * 0.7));
      }
    return h;
  }();
  return m;
}

const DropCutter& cutter(const char* spec) {
  static std::unique_ptr<DropCutter> vbit, ball;
  auto& slot = std::string(spec).rfind("vbit", 0) == 0 ? vbit : ball;
  if (!slot) slot = std::make_unique<DropCutter>(lens_map(), parse_tool(spec), 5.0);
  return *slot;
}

void run_line(benchmark::State& state, const char* spec) {
  const DropCutter& dc = cutter(spec);
  const int n = lens_map().nx;
  double y = -49.0;
  long points = 0;
  for (auto _ : state) {
    auto row = dc.line_x(y, 0, n - 1);
    benchmark::DoNotOptimize(row.data());
    points += static_cast<long>(row.size());
    y += 0.1;
    if (y > 49) y = -49;
  }
  state.SetItemsProcessed(points);
}

void run_tip(benchmark::State& state, const char* spec) {
  const DropCutter& dc = cutter(spec);
  double x = -40, y = -40;
  long points = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dc.tip_at(x, y));
    ++points;
    x += 0.0137;
    if (x > 40) x = -40, y += 0.37;
    if (y > 40) y = -40;
  }
  state.SetItemsProcessed(points);
}

void BM_LineBall1mm(benchmark::State& s) { run_line(s, "ball:1.0"); }
void BM_LineVbit30(benchmark::State& s) { run_line(s, "vbit:30:0.1"); }
void BM_TipAtBall1mm(benchmark::State& s) { run_tip(s, "ball:1.0"); }
void BM_TipAtVbit30(benchmark::State& s) { run_tip(s, "vbit:30:0.1"); }
BENCHMARK(BM_LineBall1mm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LineVbit30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TipAtBall1mm);
BENCHMARK(BM_TipAtVbit30);

}  // namespace

BENCHMARK_MAIN();
