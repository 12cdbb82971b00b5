// bench_perceptual — speed of one perceptual recipe (spec §3.10, eq. 3.18) on the §3.5.1 synthetic
// database (21 samples, Table A.3 pigments, 3 bands; measurements by Monte Carlo and the pigment
// estimate made once in set-up and not timed), under the 4700 K halogen (planck:4700):
//   BM_PerceptualRecipe    target single fit + linear guess + §3.5.4 recipe + F̃ target + LM on F̃
//   BM_PerceptualOptimise  the LM on F̃ alone, from the §3.5.4 recipe
//   BM_PerceptualDistance  one evaluation of F̃ (eq. 3.19, 3.20)
// Target from the issue: a perceptual recipe < 1 s. CPU time is the whole process; real time is wall.
#include <benchmark/benchmark.h>

#include "appfab/core/progress.h"
#include "appfab/fit/mixture.h"
#include "appfab/fit/synthetic.h"
#include "appfab/perceptual/colour_space.h"
#include "appfab/perceptual/recipe.h"

namespace {
using namespace appfab;
using namespace appfab::fit;

struct Fixture {
  PigmentSet truth = table_a3_pigments();
  Measurement target;
  ForwardModel model;
  PigmentSet global;
  perceptual::PerceptualOptions options;
  perceptual::ColourSpace colour;
  Fixture() {
    Progress::set_global_enabled(false);
    SynthOptions o;
    o.photons = 10000;
    o.seed = 5;
    const Database db = synthesize_database(truth, design_database(truth), 30.0, o);
    const auto t = design_targets(truth, 1, 9);
    target = synthesize(truth, truth.concentration_vector(t[0].concentrations), 30.0, "target", o);
    global = fit_global_pigments(model, prepare_database(model, db, SingleFitOptions{}), PigmentFitOptions{});
    colour = perceptual::colour_space(options.illuminant, target.band_centres_nm(), target.eta);
  }
};
Fixture& fixture() {
  static Fixture f;
  return f;
}

struct Start {
  MaterialFit tf;
  std::vector<BandTarget> bt;
  MixtureResult global;
};
Start global_recipe(Fixture& f) {
  Start s;
  s.tf = fit_material(f.model, f.target, SingleFitOptions{});
  s.bt = band_targets(f.target, s.tf);
  const MixtureResult lin = linear_mixture(f.model, f.global, s.tf, s.bt, MixtureOptions{});
  s.global = optimise_mixture(f.model, f.global, s.bt, lin.c, MixtureOptions{});
  return s;
}

void BM_PerceptualRecipe(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) {
    const Start s = global_recipe(f);
    const auto pt = perceptual::prepare_target(f.model, f.target, s.tf, f.colour, f.options);
    benchmark::DoNotOptimize(perceptual::optimise_perceptual(f.model, f.global, pt, f.colour, s.bt,
                                                             s.global.c, MixtureOptions{}, f.options));
  }
}
BENCHMARK(BM_PerceptualRecipe)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_PerceptualOptimise(benchmark::State& state) {
  auto& f = fixture();
  const Start s = global_recipe(f);
  const auto pt = perceptual::prepare_target(f.model, f.target, s.tf, f.colour, f.options);
  int iterations = 0;
  for (auto _ : state) {
    const auto r = perceptual::optimise_perceptual(f.model, f.global, pt, f.colour, s.bt, s.global.c,
                                                   MixtureOptions{}, f.options);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["lm_iterations"] = iterations;
}
BENCHMARK(BM_PerceptualOptimise)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_PerceptualDistance(benchmark::State& state) {
  auto& f = fixture();
  const Start s = global_recipe(f);
  const auto pt = perceptual::prepare_target(f.model, f.target, s.tf, f.colour, f.options);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        perceptual::perceptual_distance(f.model, pt, f.colour, f.options, f.global, s.global.c));
}
BENCHMARK(BM_PerceptualDistance)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
