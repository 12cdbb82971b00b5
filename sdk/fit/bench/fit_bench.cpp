// bench_fit — speed of the fitting pipeline on the §3.5.1 synthetic database (21 samples, Table A.3
// pigments, 3 bands; measurements by Monte Carlo, made once in set-up and not timed):
//   BM_PigmentEstimation  single fits of every sample + staged global fit (§3.5.2, §3.5.3)
//   BM_GlobalRecipe       target single fit + linear guess + mixture optimisation (§3.5.4)
//   BM_LocalRecipe        the same followed by the local method (§3.6, up to 5 rounds)
//   BM_FindFitRange/n     the §3.5.2 fit range of an n-sample profile (e^{-r/2}/r, a curved first 10 %),
//                         no set-up; O(n) (it was O(n^2): 10^6 samples never finished)
// Targets (docs/fit_validation.md): pigments < 5 s, global recipe < 1 s, local recipe < 10 s on 2 cores.
// CPU time is the whole process (the band fits run on worker threads); real time is wall clock.
#include <benchmark/benchmark.h>

#include <cmath>

#include "appfab/core/progress.h"
#include "appfab/fit/mixture.h"
#include "appfab/fit/synthetic.h"

namespace {
using namespace appfab;
using namespace appfab::fit;

struct Fixture {
  PigmentSet truth = table_a3_pigments();
  Database db;
  Measurement target;
  ForwardModel model;
  PreparedDatabase prepared;
  PigmentSet global;
  Fixture() {
    Progress::set_global_enabled(false);
    SynthOptions o;
    o.photons = 10000;
    o.seed = 5;
    db = synthesize_database(truth, design_database(truth), 30.0, o);
    const auto t = design_targets(truth, 1, 9);
    target = synthesize(truth, truth.concentration_vector(t[0].concentrations), 30.0, "target", o);
    prepared = prepare_database(model, db, SingleFitOptions{});
    global = fit_global_pigments(model, prepared, PigmentFitOptions{});
  }
};
Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_PigmentEstimation(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) {
    const PreparedDatabase p = prepare_database(f.model, f.db, SingleFitOptions{});
    benchmark::DoNotOptimize(fit_global_pigments(f.model, p, PigmentFitOptions{}));
  }
}
BENCHMARK(BM_PigmentEstimation)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

MixtureResult global_recipe(Fixture& f, std::vector<BandTarget>& bt) {
  const MaterialFit tf = fit_material(f.model, f.target, SingleFitOptions{});
  bt = band_targets(f.target, tf);
  const MixtureResult lin = linear_mixture(f.model, f.global, tf, bt, MixtureOptions{});
  return optimise_mixture(f.model, f.global, bt, lin.c, MixtureOptions{});
}

void BM_GlobalRecipe(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) {
    std::vector<BandTarget> bt;
    benchmark::DoNotOptimize(global_recipe(f, bt));
  }
}
BENCHMARK(BM_GlobalRecipe)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_LocalRecipe(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) {
    std::vector<BandTarget> bt;
    const MixtureResult g = global_recipe(f, bt);
    const LocalResult l = local_recipe(f.model, f.prepared, f.global, bt, g, LocalOptions{});
    state.counters["rounds"] = l.rounds;
    benchmark::DoNotOptimize(l);
  }
}
BENCHMARK(BM_LocalRecipe)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

void BM_FindFitRange(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  BandMeasurement b;
  b.centre_nm = 530;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = 0.9 + 20.0 * static_cast<double>(i) / static_cast<double>(n);
    b.r_mm.push_back(r);
    b.profile.push_back(std::exp(-0.5 * r) / r * (r < 2.9 ? 1.0 + (2.9 - r) : 1.0));
    b.profile_sigma.push_back(0.0);
  }
  for (auto _ : state) benchmark::DoNotOptimize(find_fit_range(b, FitRangeOptions{}));
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_FindFitRange)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

BENCHMARK_MAIN();
