// Throughput of the forward optics: MC photons/s (one thread and all threads), QD profile evaluations,
// rho lookups with derivatives. Run: build/release/bin/bench_optics
#include <benchmark/benchmark.h>
#include <ceres/jet.h>

#include <limits>
#include <vector>

#include "appfab/optics/mc.h"
#include "appfab/optics/qd.h"
#include "appfab/optics/rho_table.h"

namespace appfab::optics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void run_photons(benchmark::State& state, const McSlab& slab) {
  McOptions opt;
  opt.photons = std::uint64_t(state.range(0));
  opt.threads = int(state.range(1));
  opt.r_bins = 100;
  double pps = 0;
  for (auto _ : state) {
    const McResult r = run_mc(slab, McSource{}, opt);
    benchmark::DoNotOptimize(r.diffuse_reflectance);
    pps = r.photons_per_second;
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * state.range(0));
  state.counters["photons_per_s"] = pps;
}

// van de Hulst slab: n = 1, a = 0.9, g = 0.75, mu_t = 10/mm, d = 0.2 mm.
void BM_McVanDeHulst(benchmark::State& state) {
  run_photons(state, McSlab{{McLayer{0.9, 10.0, 0.75, 1.0, 0.2}}, 1.0, 1.0});
}
BENCHMARK(BM_McVanDeHulst)
    ->Args({1 << 21, 1})
    ->Args({1 << 21, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Semi-infinite n = 1.5, albedo 0.9, g = 0.
void BM_McSemiInfinite(benchmark::State& state) {
  run_photons(state, McSlab{{McLayer{0.9, 1.0, 0.0, 1.5, kInf}}, 1.0, 1.0});
}
BENCHMARK(BM_McSemiInfinite)
    ->Args({1 << 18, 1})
    ->Args({1 << 18, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// 256 radii 0.9-13.65 mm; the thickness from the benchmark argument (0 = semi-infinite).
std::vector<double> qd_radii() {
  std::vector<double> r(256);
  for (int i = 0; i < 256; ++i) r[i] = 0.9 + 0.05 * i;
  return r;
}
double qd_thickness_mm(const benchmark::State& state) {
  return state.range(0) == 0 ? kInf : double(state.range(0));
}

void BM_QdProfile256(benchmark::State& state) {
  const std::vector<double> r = qd_radii();
  const double d = qd_thickness_mm(state);
  for (auto _ : state) benchmark::DoNotOptimize(qd_profile(0.995, 1.3, 1.41, d, r));
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_QdProfile256)->Arg(0)->Arg(5)->Arg(30)->Unit(benchmark::kMicrosecond);

// Jets (the fitter's parameters), one call per radius; /0 = semi-infinite, /5 and /30 = slabs (mm).
void BM_QdProfile256Jet(benchmark::State& state) {
  using J = ceres::Jet<double, 2>;
  const std::vector<double> r = qd_radii();
  const double d = qd_thickness_mm(state);
  for (auto _ : state) {
    const QdGaussians<J> g = qd_gaussians(J(0.995, 0), J(1.3, 1), 1.41, d);
    J s(0.0);
    for (double x : r) s += g(x);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_QdProfile256Jet)->Arg(0)->Arg(5)->Arg(30)->Unit(benchmark::kMicrosecond);

// Jets through QdGaussians::profile (all radii at once, as fit::ForwardModel::profile calls it).
void BM_QdProfile256JetVector(benchmark::State& state) {
  using J = ceres::Jet<double, 2>;
  const std::vector<double> r = qd_radii();
  const double d = qd_thickness_mm(state);
  std::vector<J> out(r.size());
  for (auto _ : state) {
    const QdGaussians<J> g = qd_gaussians(J(0.995, 0), J(1.3, 1), 1.41, d);
    g.profile(r, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_QdProfile256JetVector)->Arg(0)->Arg(5)->Arg(30)->Unit(benchmark::kMicrosecond);

void BM_RhoLookupWithDerivatives(benchmark::State& state) {
  using J = ceres::Jet<double, 2>;
  const RhoTable& t = RhoTable::builtin();
  double a = 0.99;
  for (auto _ : state) {
    a = a < 0.9999 ? a + 1e-7 : 0.99;
    benchmark::DoNotOptimize(t.rho(J(a, 0), J(12.5, 1)));
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_RhoLookupWithDerivatives);

void BM_AlbedoFromRho(benchmark::State& state) {
  const RhoTable& t = RhoTable::builtin();
  for (auto _ : state) benchmark::DoNotOptimize(t.albedo_from_rho(0.8, 12.5));
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_AlbedoFromRho);

}  // namespace
}  // namespace appfab::optics

BENCHMARK_MAIN();
