// Throughput of volumetric path tracing (granular/vpt.h) against the project's MC engine (optics/mc.h)
// on the same problems: events (scattering vertices) per second per core. Both engines trace the same
// random walk (free paths -ln(u)/sigma_t, implicit capture, roulette below 1e-4 with survival 1/10), so
// their expected events per photon are equal; the MC engine does not count events, so its events/s is
// its photons/s times the events per photon VPT measures on the same problem (counter
// events_per_photon of the VPT run). Rates are per CPU second of the process (all threads): per core.
// Run: build/release/bin/bench_granular
#include <benchmark/benchmark.h>

#include <limits>

#include "appfab/granular/vpt.h"
#include "appfab/optics/mc.h"

namespace appfab::granular {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  double albedo, sigma_t, g, thickness_mm;
};
// /0: isotropic half-space, albedo 0.9; /1: van de Hulst slab (albedo 0.9, g = 0.75, sigma_t 10/mm, 0.2 mm).
Problem problem(int i) { return i == 0 ? Problem{0.9, 1.0, 0.0, kInf} : Problem{0.9, 10.0, 0.75, 0.2}; }

// Both problems on one and two threads, timed by the process's CPU time (per-core rates).
void configure(benchmark::internal::Benchmark* b) {
  for (int problem_index : {0, 1})
    for (int threads : {1, 2}) b->Args({problem_index, threads});
  b->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
}

double vpt_events_per_photon(const Problem& p) {
  Medium m{p.sigma_t, p.albedo, PhaseFunction::henyey_greenstein(p.g)};
  VptOptions o;
  o.photons = 1 << 18;
  o.seed = 99;
  return run_vpt(SlabShape{p.thickness_mm}, m, Beam{}, o).events_per_photon;
}

void BM_Vpt(benchmark::State& state) {
  const Problem p = problem(int(state.range(0)));
  Medium m{p.sigma_t, p.albedo, PhaseFunction::henyey_greenstein(p.g)};
  VptOptions o;
  o.photons = 1 << 20;
  o.threads = int(state.range(1));
  std::uint64_t events = 0;
  double seconds = 0, epp = 0;
  for (auto _ : state) {
    const VptResult r = run_vpt(SlabShape{p.thickness_mm}, m, Beam{}, o);
    benchmark::DoNotOptimize(r.reflectance);
    events += r.events;
    seconds += r.seconds;
    epp = r.events_per_photon;
  }
  (void)seconds;
  // Per CPU second of the whole process (MeasureProcessCPUTime): events per second per core, for any
  // thread count and on a loaded machine.
  state.counters["events_per_cpu_s"] = benchmark::Counter(double(events), benchmark::Counter::kIsRate);
  state.counters["events_per_photon"] = epp;
}
BENCHMARK(BM_Vpt)->Apply(configure);

void BM_Mc(benchmark::State& state) {
  const Problem p = problem(int(state.range(0)));
  const optics::McSlab slab{{optics::McLayer{p.albedo, p.sigma_t, p.g, 1.0, p.thickness_mm}}, 1.0, 1.0};
  optics::McOptions o;
  o.photons = 1 << 20;
  o.threads = int(state.range(1));
  const double epp = vpt_events_per_photon(p);  // before the timed loop
  std::uint64_t photons = 0;
  for (auto _ : state) {
    const optics::McResult r = optics::run_mc(slab, optics::McSource{}, o);
    benchmark::DoNotOptimize(r.diffuse_reflectance);
    photons += r.photons;
  }
  state.counters["events_per_cpu_s"] = benchmark::Counter(double(photons) * epp, benchmark::Counter::kIsRate);
  state.counters["events_per_photon"] = epp;
}
BENCHMARK(BM_Mc)->Apply(configure);

}  // namespace
}  // namespace appfab::granular

BENCHMARK_MAIN();
