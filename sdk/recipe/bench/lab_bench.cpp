// bench_lab — the lab loop's commands' work (recipe/compare.h, recipe/lab_database.h):
//   BM_Compare         target vs replica, five bands (Table 3.1 pigments, QD-predicted 0.9–12 mm
//                      profiles at 0.05 mm), Tables A.1/A.2's columns and ΔE00 under two
//                      illuminants: target < 10 ms
//   BM_CompareNoColour the same without the colour (the distance alone)
//   BM_DatabaseDesign  the §3.5.1 design of all six Table 3.1 dilution sets at 30 mm with the
//                      weighing plan: target < 2 s
// The local recipe (< 10 s) is bench_fit's BM_LocalRecipe.
#include <benchmark/benchmark.h>

#include "appfab/fit/mixture.h"
#include "appfab/recipe/compare.h"
#include "appfab/recipe/lab_database.h"

namespace {

using namespace appfab;

const fit::PigmentSet& table_3_1() {
  static const fit::PigmentSet s =
      fit::read_pigments(std::string(APPFAB_BENCH_DATA_DIR) + "/pigments/table_3_1.json");
  return s;
}

Measurement predicted(const std::map<std::string, double>& recipe, const std::string& name) {
  const fit::PigmentSet& s = table_3_1();
  std::vector<double> r;
  for (double x = 0.9; x <= 12.0 + 1e-9; x += 0.05) r.push_back(x);
  const fit::ForwardModel model;
  return fit::predicted_measurement(fit::predict(model, s, s.concentration_vector(recipe), 20, r), name, 20,
                                    model.eta, 0.01, 1e-4);
}

void compare(benchmark::State& state, const recipe::CompareOptions& o) {
  const Measurement t = predicted({{"white", 0.002}, {"yellow", 0.002}, {"red", 0.00003}}, "target");
  const Measurement r = predicted({{"white", 0.0021}, {"yellow", 0.0019}, {"red", 0.000032}}, "replica");
  for (auto _ : state) benchmark::DoNotOptimize(recipe::compare_measurements(t, "target", r, "replica", o));
}

void BM_Compare(benchmark::State& state) { compare(state, {}); }
BENCHMARK(BM_Compare)->Unit(benchmark::kMillisecond);

void BM_CompareNoColour(benchmark::State& state) {
  recipe::CompareOptions o;
  o.illuminants = {"D65"};
  compare(state, o);
}
BENCHMARK(BM_CompareNoColour)->Unit(benchmark::kMillisecond);

void BM_DatabaseDesign(benchmark::State& state) {
  const fit::ForwardModel model;
  for (auto _ : state) {
    const recipe::DatabaseDesign d =
        recipe::design_database(table_3_1(), model, recipe::DesignOptions{}, "bench");
    benchmark::DoNotOptimize(d.samples.data());
  }
}
BENCHMARK(BM_DatabaseDesign)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
