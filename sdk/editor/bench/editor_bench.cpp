// bench_editor — the editor's response to a click (spec §3.7, Fig. 3.7): the current recipe and all
// twelve variations (±L*, ±a*, ±b*, ±T, ±S, ±R) recomputed with their shadow-edge previews at 256²
// px (docs/editor.md: target < 50 ms on the 2-core machine).
//   bench_editor [benchmark flags]
//   bench_editor --png DIR   writes the current recipe's preview and the twelve variations' to DIR, then
//   exits
#include <benchmark/benchmark.h>

#include <cstring>
#include <filesystem>

#include "appfab/editor/editor.h"

namespace {

using namespace appfab;

recipe::Recipe six_pigments() {
  recipe::Recipe r;
  r.name = "six";
  r.concentrations = {{"white", 0.01},   {"yellow", 0.002}, {"red", 0.001},
                      {"green", 0.0008}, {"blue", 0.0006},  {"black", 0.0002}};
  r.thickness_mm = 10.0;
  return r;
}

// Spec Table A.3 pigments (three bands), all six in the recipe.
void BM_EditorTwelveVariations256(benchmark::State& state) {
  const editor::Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  editor::EditorOptions o;  // 256² previews at 0.05 mm/px
  const recipe::Recipe r = six_pigments();
  int available = 0;
  for (auto _ : state) {
    const editor::EditorState st = ed.evaluate(r, std::nullopt, o);
    available = 0;
    for (const auto& v : st.variations) available += v.available;
    benchmark::DoNotOptimize(st.current.preview.rgb.data.data());
  }
  state.counters["available"] = available;
}
BENCHMARK(BM_EditorTwelveVariations256)->Unit(benchmark::kMillisecond);

// The same without previews: the numerical part alone (Jacobian, SVD, bases, gamut, 13 states).
void BM_EditorTwelveVariationsNoPreview(benchmark::State& state) {
  const editor::Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  editor::EditorOptions o;
  o.previews = false;
  const recipe::Recipe r = six_pigments();
  for (auto _ : state) benchmark::DoNotOptimize(ed.evaluate(r, std::nullopt, o).variations.size());
}
BENCHMARK(BM_EditorTwelveVariationsNoPreview)->Unit(benchmark::kMillisecond);

// One 256² preview.
void BM_ShadowEdge256(benchmark::State& state) {
  const fit::PigmentSet set = fit::table_a3_pigments();
  const fit::ForwardModel model;
  const recipe::RecipeColorModel colour = recipe::RecipeColorModel::with_defaults(set, model, "D65");
  const editor::Slab slab = editor::slab_from_mix(
      set, model, editor::full_concentrations(set, editor::fractions_of(set, six_pigments())), 10.0);
  const editor::EdgeOptions o;
  for (auto _ : state)
    benchmark::DoNotOptimize(editor::render_shadow_edge(slab, colour.colorimeter(), o).rgb.data.data());
}
BENCHMARK(BM_ShadowEdge256)->Unit(benchmark::kMillisecond);

int write_pngs(const std::string& dir) {
  const editor::Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  const editor::EditorState st = ed.evaluate(six_pigments(), std::nullopt, editor::EditorOptions{});
  std::filesystem::create_directories(dir);
  editor::write_png(dir + "/current.png", st.current.preview.rgb);
  for (const auto& v : st.variations)
    if (v.state) editor::write_png(dir + "/" + v.name + ".png", v.state->preview.rgb);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--png") == 0) return write_pngs(argv[2]);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
