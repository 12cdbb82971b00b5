// bench_editor — the editor's response to a click (spec §3.7, Fig. 3.7): the current recipe and all
// twelve variations (±L*, ±a*, ±b*, ±T, ±S, ±R) recomputed with their shadow-edge previews at 256²
// px (docs/editor.md: target < 50 ms on the 2-core machine).
//   bench_editor [benchmark flags]
//   bench_editor --sheet out.png          Fig. 3.7 as one picture (write_sheet), then exit
//   bench_editor --side-by-side out.png   a recipe against its +T variation (render_side_by_side), then exit
//   bench_editor --report                 what each variation does to Lab and <sigma_t> (docs/editor.md)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>

#include "appfab/color/difference.h"

#include "appfab/editor/editor.h"

namespace {

using namespace appfab;

// All six Table A.3 pigments; scale 0.1 makes a translucent recipe (diffusion length ~2 mm).
recipe::Recipe six_pigments(double scale = 1.0) {
  recipe::Recipe r;
  r.name = "six";
  r.concentrations = {{"white", 0.01 * scale},   {"yellow", 0.002 * scale}, {"red", 0.001 * scale},
                      {"green", 0.0008 * scale}, {"blue", 0.0006 * scale},  {"black", 0.0002 * scale}};
  r.thickness_mm = 10.0;
  return r;
}

// Spec Table A.3 pigments (three bands), all six in the recipe; the argument is EditorOptions::threads.
// Wall time and the whole process's CPU time (both threads).
void BM_EditorTwelveVariations256(benchmark::State& state) {
  const editor::Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  editor::EditorOptions o;  // 256² previews at 0.05 mm/px
  o.threads = static_cast<int>(state.range(0));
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
BENCHMARK(BM_EditorTwelveVariations256)
    ->Arg(1)
    ->Arg(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The same without previews: the numerical part alone (Jacobian, SVD, bases, gamut, 13 states).
void BM_EditorTwelveVariationsNoPreview(benchmark::State& state) {
  const editor::Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  editor::EditorOptions o;
  o.previews = false;
  o.threads = 1;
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

// Fig. 3.7 as one picture: row 1 the current recipe and ±L*, ±a*, ±b*; row 2 the current recipe and
// ±T, ±S, ±R; tiles of 128² px at 0.1 mm/px, unavailable variations black (the spec's "blacked out"),
// for the translucent recipe (six_pigments(0.1)) and the dense one (six_pigments()) below it.
int write_sheet(const std::string& path) {
  const editor::Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  editor::EditorOptions o;
  o.preview.width_px = o.preview.height_px = 128;
  o.preview.mm_per_px = 0.1;
  const int tile = 128, gap = 4, cols = 7, rows = 4;
  Image8 sheet(cols * tile + (cols + 1) * gap, rows * tile + (rows + 1) * gap, 3, 128);
  auto put = [&](int col, int row, const Image8* img) {
    for (int y = 0; y < tile; ++y)
      for (int x = 0; x < tile; ++x)
        for (int c = 0; c < 3; ++c)
          sheet.at(gap + col * (tile + gap) + x, gap + row * (tile + gap) + y, c) =
              img ? img->at(x, y, c) : 0;
  };
  for (int block = 0; block < 2; ++block) {
    const editor::EditorState st = ed.evaluate(six_pigments(block == 0 ? 0.1 : 1.0), std::nullopt, o);
    for (int row = 0; row < 2; ++row) {
      put(0, 2 * block + row, &st.current.preview.rgb);
      for (int k = 0; k < 6; ++k) {
        const editor::Variation& v = st.variations[static_cast<std::size_t>(row * 6 + k)];
        put(k + 1, 2 * block + row, v.state ? &v.state->preview.rgb : nullptr);
      }
    }
  }
  editor::write_png(path, sheet);
  return 0;
}

// render_side_by_side as `appfab compare` uses it: the translucent recipe (left) against its +T
// variation (right, ⟨σ_t⟩ × 1.2, same colour), 256 × 128 px each at 0.05 mm/px.
int write_side_by_side(const std::string& path) {
  const editor::Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  editor::EditorOptions o;
  o.previews = false;
  const editor::EditorState st = ed.evaluate(six_pigments(0.1), std::nullopt, o);
  const editor::Variation& t = st.variations[6];
  if (!t.state) return 1;
  editor::EdgeOptions e;
  e.height_px = 128;
  editor::write_png(
      path,
      editor::render_side_by_side(st.current.slab, t.state->slab, ed.colour_model().colorimeter(), e).rgb);
  return 0;
}

// The measured figures of docs/editor.md: what each variation does to Lab and ⟨σ_t⟩.
int report(double scale) {
  const editor::Editor ed(fit::table_a3_pigments(), fit::ForwardModel{}, "D65");
  editor::EditorOptions o;
  o.previews = false;
  const editor::EditorState st = ed.evaluate(six_pigments(scale), std::nullopt, o);
  const color::Lab& l0 = st.current.lab;
  std::printf("current: L* %.3f a* %.3f b* %.3f  <sigma_t> %.4f /mm  (lab_step %.3g, sigma_t_scale %.3g)\n",
              l0.L, l0.a, l0.b, st.current.mean_sigma_t_per_mm, o.lab_step, o.sigma_t_scale);
  std::printf("singular values of J: %.6g %.6g %.6g\n", st.jacobian.singular_values[0],
              st.jacobian.singular_values[1], st.jacobian.singular_values[2]);
  std::printf("%-4s %-9s %9s %9s %9s %12s %12s  %s\n", "var", "available", "dL*", "da*", "db*", "dE00_err",
              "sigma_t/cur", "reason");
  for (std::size_t i = 0; i < st.variations.size(); ++i) {
    const editor::Variation& v = st.variations[i];
    if (!v.state) {
      std::printf("%-4s %-9s %9s %9s %9s %12s %12s  %s\n", v.name.c_str(), "no", "", "", "", "", "",
                  v.reason.c_str());
      continue;
    }
    const color::Lab& l = v.state->lab;
    color::Lab want = l0;  // the requested colour: current + ΔLab (colour), current (translucency)
    if (i < 6) {
      const double d = (i % 2 == 0 ? 1.0 : -1.0) * o.lab_step;
      (i < 2 ? want.L : i < 4 ? want.a : want.b) += d;
    }
    std::printf("%-4s %-9s %9.4f %9.4f %9.4f %12.3e %12.6f\n", v.name.c_str(), "yes", l.L - l0.L, l.a - l0.a,
                l.b - l0.b, color::ciede2000(l, want),
                v.state->mean_sigma_t_per_mm / st.current.mean_sigma_t_per_mm);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--sheet") == 0) return write_sheet(argv[2]);
  if (argc == 3 && std::strcmp(argv[1], "--side-by-side") == 0) return write_side_by_side(argv[2]);
  if (argc == 2 && std::strcmp(argv[1], "--report") == 0) return report(1.0) | report(0.1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
