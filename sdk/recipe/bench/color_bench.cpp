// bench_recipe_color — the colour of one recipe, P_Lab(c, d) of §3.7.1 (recipe/color.h): target
// < 20 µs per call (docs/colour.md). The model (reconstruction, tristimulus weights) is built once.
#include <benchmark/benchmark.h>

#include "appfab/recipe/color.h"

namespace {

using namespace appfab;

// Spec Table A.3's pigments (3 bands).
void BM_RecipeLabTableA3(benchmark::State& state) {
  const fit::PigmentSet s = fit::table_a3_pigments();
  const recipe::RecipeColorModel m = recipe::RecipeColorModel::with_defaults(s, fit::ForwardModel{}, "D65");
  const std::vector<double> c = s.concentration_vector({{"white", 0.01}, {"red", 0.002}, {"yellow", 0.003}});
  for (auto _ : state) benchmark::DoNotOptimize(m.lab(c, 30.0));
}
BENCHMARK(BM_RecipeLabTableA3)->Unit(benchmark::kMicrosecond);

// The same pigments on the instrument's five bands (450–650 nm, Σ interpolated linearly between
// the Table A.3 bands): the ρ lookups dominate, one per band.
void BM_RecipeLabFiveBands(benchmark::State& state) {
  const fit::PigmentSet a3 = fit::table_a3_pigments();
  fit::PigmentSet s = a3;
  s.band_centres_nm = {450, 500, 550, 600, 650};
  auto interp = [&](const std::vector<double>& v, double nm) {
    const auto& c = a3.band_centres_nm;
    if (nm <= c[0]) return v[0];
    if (nm >= c[2]) return v[2];
    const int i = nm < c[1] ? 0 : 1;
    const double t = (nm - c[i]) / (c[i + 1] - c[i]);
    return v[i] + t * (v[i + 1] - v[i]);
  };
  for (std::size_t p = 0; p < s.components.size(); ++p) {
    s.sigma_s_per_mm[p].clear();
    s.sigma_a_per_mm[p].clear();
    for (double nm : s.band_centres_nm) {
      s.sigma_s_per_mm[p].push_back(interp(a3.sigma_s_per_mm[p], nm));
      s.sigma_a_per_mm[p].push_back(interp(a3.sigma_a_per_mm[p], nm));
    }
  }
  const recipe::RecipeColorModel m =
      recipe::RecipeColorModel::with_defaults(s, fit::ForwardModel{}, "planck:4700");
  const std::vector<double> c = s.concentration_vector({{"white", 0.01}, {"red", 0.002}, {"yellow", 0.003}});
  for (auto _ : state) benchmark::DoNotOptimize(m.lab(c, 30.0));
}
BENCHMARK(BM_RecipeLabFiveBands)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
