// bench_lens — where the time of a lens design goes (spec Fig. 4.4 size: 128×128 facets with
// 11×11 micro-facets from 1024×1024 images). Run: build/release/bin/bench_lens
//   --benchmark_filter=Design/128 for the end-to-end figure; every stage is also timed alone.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <string>

#include "appfab/core/progress.h"
#include "appfab/lens/design.h"
#include "appfab/lens/example.h"
#include "appfab/lens/universal.h"
#include "appfab/lens/variants.h"
#include "appfab/mesh/solid.h"

namespace appfab::lens {
namespace {

struct Inputs {
  ImageF source, target;
  explicit Inputs(int size) : source(random_circles(size, 4 * size, 1)), target(picture(size)) {}
};

LensSetup setup_for(int n) {
  LensSetup s;
  s.facets = n;
  s.microfacets = 11;
  return s;
}

void BM_Design(benchmark::State& state) {
  Progress::set_global_enabled(false);
  const int n = static_cast<int>(state.range(0)), size = 8 * n;
  const Inputs in(size);
  DesignOptions o;
  double psnr = 0, ssim_value = 0;
  std::map<std::string, double> seconds;
  for (auto _ : state) {
    const DesignResult r = design_lens(setup_for(n), in.source, in.target, o);
    psnr = r.psnr_db;
    ssim_value = r.ssim;
    seconds = r.seconds;
  }
  for (const auto& [stage, sec] : seconds) state.counters["s_" + stage] = benchmark::Counter(sec);
  state.counters["psnr_db"] = benchmark::Counter(psnr);
  state.counters["ssim"] = benchmark::Counter(ssim_value);
}
BENCHMARK(BM_Design)->Arg(32)->Arg(64)->Arg(128)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// Fig. 4.14: a nine-view lens (circular cross, inner cone 1.15°), every view the panda; the
// Fig. 4.3 outer loop included. Counters: every view's PSNR (worst and mean), rounds kept.
void BM_DesignNineView(benchmark::State& state) {
  Progress::set_global_enabled(false);
  const int n = static_cast<int>(state.range(0)), size = 8 * n;
  const Inputs in(size);
  const LensSetup setup = setup_for(n);
  const std::vector<LensView> views = circular_cross_views(setup, 1.15);
  VariantOptions o;
  VariantResult r;
  for (auto _ : state) r = design_variant_lens(setup, {in.source}, {in.target}, views, o);
  double worst = 1e9, mean = 0;
  for (const ViewResult& v : r.views) worst = std::min(worst, v.psnr_db), mean += v.psnr_db / r.views.size();
  for (const auto& [stage, sec] : r.design.seconds) state.counters["s_" + stage] = benchmark::Counter(sec);
  state.counters["psnr_db_worst"] = worst;
  state.counters["psnr_db_mean"] = mean;
  state.counters["round_kept"] = r.rounds_kept;
  state.counters["rounds"] = static_cast<double>(r.round_mean_psnr_db.size());
}
BENCHMARK(BM_DesignNineView)->Arg(32)->Arg(128)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_Matching(benchmark::State& state) {
  Progress::set_global_enabled(false);
  const int n = static_cast<int>(state.range(0)), size = 8 * n;
  const Inputs in(size);
  MatchingOptions o;
  for (auto _ : state) {
    const MatchResult r = match_facets(setup_for(n), in.source, in.target, o);
    benchmark::DoNotOptimize(r.lists.data());
    state.counters["scores"] = static_cast<double>(r.scores_evaluated);
  }
}
BENCHMARK(BM_Matching)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Simulate(benchmark::State& state) {
  Progress::set_global_enabled(false);
  const int px = static_cast<int>(state.range(0));
  const LensSurface surf(setup_for(128), 20.0f);
  const ImageF src = random_circles(1024, 4096, 2);
  SimulateOptions o;
  o.width_px = o.height_px = px;
  for (auto _ : state) benchmark::DoNotOptimize(simulate_view(surf, src, o).view.data.data());
  state.SetItemsProcessed(state.iterations() * px * px);
}
BENCHMARK(BM_Simulate)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();

// The mesh stage's CGAL checks (mesh/check.cpp) on a solid of the N = 128 × 11 × 11 layout
// (1408² top samples, ~4·10⁶ faces): each lenslet a tilted paraboloid, a step between facets.
// Arg: faces per self-intersection tile (the default 8192, or 2⁴⁰: one tile, i.e. CGAL's
// sequential does_self_intersect on the whole mesh). Run with
//   bench_lens --benchmark_filter=MeshCheck
void BM_MeshCheck(benchmark::State& state) {
  const LensSurface layout(setup_for(128), 20.0f);
  const int S = layout.samples, q = layout.per_facet;
  std::vector<double> xs(S), ys(S);
  for (int k = 0; k < S; ++k) xs[k] = ys[k] = layout.x_mm(k);
  std::vector<float> zs(static_cast<std::size_t>(S) * S);
  for (int j = 0; j < S; ++j)
    for (int i = 0; i < S; ++i) {
      const int fi = i / q, fj = j / q;
      const double u = (i % q) / (q - 1.0) - 0.5, v = (j % q) / (q - 1.0) - 0.5;
      const double tilt = 0.6 * std::sin(0.7 * fi + 1.3 * fj),
                   depth = 0.3 + 0.1 * std::cos(0.9 * fi - 0.4 * fj);
      zs[static_cast<std::size_t>(j) * S + i] = static_cast<float>(
          29.0 + 8.0 * std::sin(0.05 * fi) * std::cos(0.04 * fj) + tilt * (u - v) - depth * (u * u + v * v));
    }
  const mesh::Solid solid = mesh::build_grid_solid(xs, ys, zs);
  mesh::CheckOptions o;
  o.faces_per_tile = static_cast<std::size_t>(state.range(0));
  mesh::SolidCheck c;
  for (auto _ : state) c = mesh::check_solid(solid, o);
  state.counters["faces"] = static_cast<double>(c.faces);
  state.counters["ok"] = c.ok() ? 1 : 0;
  state.counters["s_build"] = c.seconds_build;
  state.counters["s_validity"] = c.seconds_validity;
  state.counters["s_self_intersection"] = c.seconds_self_intersection;
}
BENCHMARK(BM_MeshCheck)
    ->Arg(8192)
    ->Arg(int64_t{1} << 40)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// A universal lens (§4.4, the Fig. 4.9/4.10 size: 16 × 16 facets, 11 × 11 micro-facets, the
// `lens universal` defaults) and one in-painted 512² source with its camouflage (256² view).
void BM_UniversalInpaint(benchmark::State& state) {
  LensSetup s = setup_for(static_cast<int>(state.range(0)));
  s.base_thickness_mm = 10;
  s.search_fraction = 0.06;
  const ImageF target = picture(256);
  for (auto _ : state) {
    const UniversalLens lens = design_universal(s, 512, 512, {}, {});
    const InpaintResult r = inpaint_source(lens, 512, 512, target, {}, {}, {}, {});
    benchmark::DoNotOptimize(r.source.data.data());
  }
}
BENCHMARK(BM_UniversalInpaint)
    ->Arg(16)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace appfab::lens

BENCHMARK_MAIN();
