// bench_recipe_color — the colour of one recipe, P_Lab(c, d) of §3.7.1 (recipe/color.h): target
// < 20 µs per call (docs/colour.md). The model (reconstruction, tristimulus weights) is built once.
//   bench_recipe_color [benchmark flags]
//   bench_recipe_color --swatches out.png   the Table A.3 pigments' colours (below), then exit
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>

#include "appfab/io/png.h"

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

// One row per illuminant (D65, A, planck:4700), one swatch per mix: 1 % white in the base alone, then
// with 0.2 % of each coloured pigment, 30 mm thick (spec Table A.3 Σ). Clipped colours get a black
// corner mark (SrgbColour::clipped).
void write_swatches(const std::string& path) {
  const fit::PigmentSet s = fit::table_a3_pigments();
  const std::vector<std::string> pigments{"", "yellow", "red", "green", "blue", "black"};
  const std::vector<std::string> lights{"D65", "A", "planck:4700"};
  const int cell = 64;
  ImageF img(cell * int(pigments.size()), cell * int(lights.size()), 3, 1.0f);
  for (std::size_t row = 0; row < lights.size(); ++row) {
    const recipe::RecipeColorModel m =
        recipe::RecipeColorModel::with_defaults(s, fit::ForwardModel{}, lights[row]);
    for (std::size_t col = 0; col < pigments.size(); ++col) {
      std::map<std::string, double> mix{{"white", 0.01}};
      if (!pigments[col].empty()) mix[pigments[col]] = 0.002;
      const color::SrgbColour c = m.srgb(s.concentration_vector(mix), 30.0);
      const color::Lab lab = m.lab(s.concentration_vector(mix), 30.0);
      std::printf("%-12s white 1%%%s%-7s  L* %6.2f a* %7.2f b* %7.2f  sRGB %3d %3d %3d%s\n",
                  lights[row].c_str(), pigments[col].empty() ? "" : " + 0.2% ", pigments[col].c_str(), lab.L,
                  lab.a, lab.b, c.rgb8[0], c.rgb8[1], c.rgb8[2], c.clipped ? "  (clipped)" : "");
      for (int y = 2; y < cell - 2; ++y)
        for (int x = 2; x < cell - 2; ++x) {
          const bool mark = c.clipped && x < 10 && y < 10;
          img.at(int(col) * cell + x, int(row) * cell + y, 0) = mark ? 0.0f : float(c.encoded.r);
          img.at(int(col) * cell + x, int(row) * cell + y, 1) = mark ? 0.0f : float(c.encoded.g);
          img.at(int(col) * cell + x, int(row) * cell + y, 2) = mark ? 0.0f : float(c.encoded.b);
        }
    }
  }
  write_png(path, img);
  std::printf("wrote %s\n", path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--swatches") == 0) try {
        write_swatches(argv[i + 1]);
        return 0;
      } catch (const appfab::Error& e) {
        std::fprintf(stderr, "bench_recipe_color: error: %s\n", e.what());
        return 1;
      }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
