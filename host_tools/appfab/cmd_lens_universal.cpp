// appfab lens universal — universal steganographic lenses (spec §4.4): one lens, a computed
// printable source per target (animations, Fig. 4.9; question/answer with a mask, Fig. 4.10).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/heightmap.h"
#include "appfab/io/plot.h"
#include "appfab/io/png.h"
#include "appfab/lens/design.h"
#include "appfab/lens/simulate.h"
#include "appfab/lens/universal.h"
#include "cli.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

struct UniversalArgs {
  std::vector<std::string> targets, backgrounds;
  std::string out, mask, camouflage;
  lens::LensSetup setup;
  lens::UniversalOptions universal;
  lens::InpaintOptions inpaint;
  int source_px = 512;
  bool json = false;
  UniversalArgs() {
    setup.facets = 16;             // Figs. 4.9, 4.10: 16 × 16 facets
    setup.base_thickness_mm = 10;  // random darts tilt facets more than matched ones: room in the 40 mm stock
    setup.search_fraction = 0.06;  // ±3 % of the width: each facet draws among its own patch's sub-regions
  }
};

ImageF load_gray_png(const std::string& path) { return to_gray(read_png(path)); }

void run_universal(UniversalArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  a.setup.validate();
  a.universal.validate();
  a.inpaint.validate();
  require(a.source_px >= 8 && a.source_px <= 16384, "--source-px", a.source_px, "must be in [8, 16384]");
  require(a.backgrounds.empty() || a.backgrounds.size() == 1 || a.backgrounds.size() == a.targets.size(),
          "--background: give none, one, or one per --target (" + std::to_string(a.targets.size()) + ")");
  const int W = a.source_px, H = a.source_px;
  const ImageF mask = a.mask.empty() ? ImageF() : load_gray_png(a.mask);
  if (!mask.empty())
    require(mask.width == W && mask.height == H, "--mask '" + a.mask + "' is " + std::to_string(mask.width) +
                                                     "x" + std::to_string(mask.height) + ", the source is " +
                                                     std::to_string(W) + "x" + std::to_string(H) +
                                                     " (--source-px): they must match");
  std::vector<ImageF> targets, backgrounds;
  for (const auto& t : a.targets) targets.push_back(load_gray_png(t));
  for (const auto& b : a.backgrounds) {
    backgrounds.push_back(load_gray_png(b));
    require(backgrounds.back().width == W && backgrounds.back().height == H,
            "--background '" + b + "' is " + std::to_string(backgrounds.back().width) + "x" +
                std::to_string(backgrounds.back().height) + ", the source is " + std::to_string(W) + "x" +
                std::to_string(H) + " (--source-px): they must match");
  }
  const ImageF exemplar = a.camouflage.empty() ? ImageF() : load_gray_png(a.camouflage);
  StagedFolder result(a.out, "--out", "lens.json");
  const std::filesystem::path dir(result.path());

  const lens::UniversalLens lens = lens::design_universal(a.setup, W, H, mask, a.universal);
  const double design_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double dpi = W / a.setup.source_width_for(W) * 25.4;
  nlohmann::json per_target = nlohmann::json::array();
  for (std::size_t k = 0; k < targets.size(); ++k) {
    // The view the lens is checked at: the target resampled to N·p, p = 16 (or the target's own
    // size when smaller), as `lens design` matches it.
    const int n = a.setup.facets, p = std::clamp(targets[k].width / n, 1, 16);
    const ImageF t = lens::resample_area(targets[k], 0, 0, static_cast<double>(targets[k].width) / (n * p),
                                         static_cast<double>(targets[k].height) / (n * p), n * p, n * p);
    const ImageF& bg = backgrounds.empty() ? ImageF() : backgrounds[backgrounds.size() == 1 ? 0 : k];
    lens::InpaintOptions io = a.inpaint;
    io.seed = a.inpaint.seed + k;
    const lens::InpaintResult ip = lens::inpaint_source(lens, W, H, t, bg, mask, exemplar, io);
    lens::SimulateOptions so;
    so.width_px = so.height_px = n * p;
    const ImageF view = lens::simulate_view(lens.surface, ip.source, so).view;
    const std::string tag = std::to_string(k + 1);
    write_png_dpi((dir / ("source_" + tag + ".png")).string(), ip.source, dpi);
    write_png((dir / ("view_" + tag + ".png")).string(), view);
    write_png((dir / ("target_" + tag + ".png")).string(), t);
    const double psnr = lens::psnr_db(view, t);
    per_target.push_back({{"target", a.targets[k]},
                          {"source", "source_" + std::to_string(k + 1) + ".png"},
                          {"psnr_db", std::isfinite(psnr) ? psnr : 999.0},
                          {"ssim", lens::ssim(view, t)},
                          {"sirt_iterations", ip.iterations},
                          {"sirt_relative_residual", ip.relative_error}});
  }
  lens::write_lens_files(dir.string(), a.setup, lens.map.fpts, lens.surface, nullptr);
  write_heightmap_png((dir / "heightmap.png").string(), lens.surface.to_heightmap());
  int max_overlap = 0;
  write_png((dir / "heatmap.png").string(), lens::patch_heatmap(a.setup, W, H, lens.map.fpts, &max_overlap));
  write_png((dir / "surface.png").string(),
            lens::render_shaded(lens.surface, std::min(1024, 4 * lens.surface.samples)));
  const std::vector<long> hist = lens::coverage_histogram(a.setup, W, H, lens.map.fpts);
  PlotSeries ps;
  ps.label = "universal lens";
  ps.markers = true;
  for (std::size_t c = 0; c < hist.size(); ++c) {
    ps.x.push_back(static_cast<double>(c));
    ps.y.push_back(static_cast<double>(hist[c]) / (static_cast<double>(W) * H));
  }
  SvgPlot plot("Facets per source pixel (Fig. 4.7)", "facets covering the pixel",
               "fraction of source pixels");
  plot.add(ps);
  plot.write((dir / "coverage.svg").string());
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json report = {{"format", "appfab.lens_universal_report"},
                           {"version", 1},
                           {"facets", a.setup.facets},
                           {"microfacets", a.setup.microfacets},
                           {"subdivisions", a.universal.subdivisions},
                           {"seed", a.universal.seed},
                           {"source_px", W},
                           {"source_dpi", dpi},
                           {"coverage_histogram", hist},
                           {"heatmap_max_overlap", max_overlap},
                           {"fewest_candidates", lens.map.fewest_candidates},
                           {"heights",
                            {{"iterations", lens.heights.iterations},
                             {"converged", lens.heights.converged},
                             {"last_change_mm", lens.heights.last_change_mm}}},
                           {"thickness_mm_min", lens.surface.min_z()},
                           {"thickness_mm_max", lens.surface.max_z()},
                           {"max_slope_deg", lens.surface.max_slope_deg()},
                           {"targets", per_target},
                           {"seconds_design", design_s},
                           {"seconds", total}};
  write_file_atomic((dir / "report.json").string(), report.dump(2) + "\n");
  result.commit();
  if (a.json) {
    print_json(report);
  } else {
    std::cout << "universal lens: " << a.setup.facets << "x" << a.setup.facets << " facets, thickness "
              << lens.surface.min_z() << ".." << lens.surface.max_z() << " mm, sources at " << dpi
              << " dpi\n";
    for (const auto& t : per_target)
      std::cout << "  " << t["source"].get<std::string>() << ": PSNR " << t["psnr_db"].get<double>()
                << " dB\n";
    std::cout << "written: " << a.out << "\n";
  }
}

struct CoverageArgs {
  std::vector<std::string> lenses, sources;
  std::string out;
  bool json = false;
};

// appfab lens coverage: Fig. 4.7's counts as a histogram, one series per lens (a universal lens
// beside a source-optimised one).
void run_coverage(CoverageArgs& a) {
  require(a.lenses.size() == a.sources.size(), "--source: give one per --lens (" +
                                                   std::to_string(a.lenses.size()) + " lenses, " +
                                                   std::to_string(a.sources.size()) + " sources)");
  SvgPlot plot("Facets per source pixel (Fig. 4.7)", "facets covering the pixel",
               "fraction of source pixels");
  plot.set_log_y(true);
  nlohmann::json doc = {{"lenses", nlohmann::json::array()}};
  for (std::size_t k = 0; k < a.lenses.size(); ++k) {
    require_complete_lens(a.lenses[k]);
    const lens::LensFile lf = lens::read_lens_json(a.lenses[k]);
    const ImageF src = read_png(a.sources[k]);
    const std::vector<long> hist = lens::coverage_histogram(lf.setup, src.width, src.height, lf.chosen);
    PlotSeries ps;
    ps.label = a.lenses[k];
    ps.markers = true;
    for (std::size_t c = 0; c < hist.size(); ++c) {
      ps.x.push_back(static_cast<double>(c));
      ps.y.push_back(static_cast<double>(hist[c]) / (static_cast<double>(src.width) * src.height));
    }
    plot.add(ps);
    doc["lenses"].push_back({{"lens", a.lenses[k]},
                             {"source_px", {src.width, src.height}},
                             {"max_count", hist.size() - 1},
                             {"histogram", hist}});
  }
  plot.write(a.out);
  if (a.json) {
    print_json(doc);
  } else {
    for (const auto& l : doc["lenses"])
      std::cout << l["lens"].get<std::string>() << ": at most " << l["max_count"]
                << " facets on a source pixel\n";
    std::cout << "written: " << a.out << "\n";
  }
}

void register_lens_universal(CLI::App& app, Globals&) {
  CLI::App* lens_cmd = app.get_subcommand("lens");
  static UniversalArgs a;
  auto* u = lens_cmd->add_subcommand(
      "universal", "Design a universal lens (§4.4) and compute a printable source for each target");
  reads(u->add_option("--target", a.targets, "Target image (PNG); repeat for an animation")
            ->required()
            ->check(CLI::ExistingFile));
  writes_folder(u->add_option("--out", a.out, "Output folder (replaced as a whole)")->required());
  reads(u->add_option("--mask", a.mask, "Reserved source pixels (PNG, > 0.5), --source-px square")
            ->check(CLI::ExistingFile));
  reads(u->add_option("--background", a.backgrounds,
                      "Source background (PNG, --source-px square): the question of a Q/A lens; one or one "
                      "per target")
            ->check(CLI::ExistingFile));
  reads(u->add_option("--camouflage", a.camouflage,
                      "Texture exemplar for the camouflage (PNG; default: the "
                      "in-painted pixels)")
            ->check(CLI::ExistingFile));
  u->add_option("--source-px", a.source_px, "Source image side (px)")->capture_default_str();
  u->add_option("--facets", a.setup.facets, "Facets per side, N")->capture_default_str();
  u->add_option("--microfacets", a.setup.microfacets, "Micro-facets per facet side, m")
      ->capture_default_str();
  u->add_option("--lens-mm", a.setup.lens_mm, "Lens side (mm)")->capture_default_str();
  u->add_option("--source-gap-mm", a.setup.source_gap_mm, "Lens bottom to source (mm)")
      ->capture_default_str();
  u->add_option("--eye-mm", a.setup.eye_mm, "Eye height above the lens bottom (mm)")->capture_default_str();
  u->add_option("--ior", a.setup.ior, "Refractive index")->capture_default_str();
  u->add_option("--base-mm", a.setup.base_thickness_mm, "Thinnest point of the lens (mm)")
      ->capture_default_str();
  u->add_option("--max-thickness-mm", a.setup.max_thickness_mm, "Thickest allowed point (mm)")
      ->capture_default_str();
  u->add_option("--source-width-mm", a.setup.source_width_mm,
                "Printed source width (mm); 0: dpi or lens size");
  u->add_option("--source-dpi", a.setup.source_dpi,
                "Printed source resolution (dpi), when no width is given");
  u->add_option("--search-fraction", a.setup.search_fraction, "Dart window / source width")
      ->capture_default_str();
  u->add_option("--subdivisions", a.universal.subdivisions, "Sub-regions per patch side, k (FPT scale 1/k)")
      ->capture_default_str();
  u->add_option("--seed", a.universal.seed, "Dart-throwing seed")->capture_default_str();
  u->add_option("--camouflage-rings", a.inpaint.camouflage_rings,
                "Unused sub-regions around used ones filled with texture (0: none)")
      ->capture_default_str();
  u->add_option("--texture-seed", a.inpaint.seed, "Texture synthesis seed (+ target index)")
      ->capture_default_str();
  add_json_flag(u, a.json);
  u->callback([] { run_universal(a); });

  static CoverageArgs c;
  auto* cov = lens_cmd->add_subcommand(
      "coverage", "How many facets look at each source pixel (Fig. 4.7), as a histogram");
  reads(
      cov->add_option("--lens", c.lenses, "lens.json; repeat to compare lenses")
          ->required()
          ->check(CLI::ExistingFile),
      [](const std::string& v) {
        return std::vector<std::string>{v, (std::filesystem::path(v).parent_path() / "report.json").string()};
      });
  reads(cov->add_option("--source", c.sources,
                        "The lens's source image (PNG; its size places it), one per --lens")
            ->required()
            ->check(CLI::ExistingFile));
  writes(cov->add_option("--out", c.out, "Histogram (SVG)")->required());
  add_json_flag(cov, c.json);
  cov->callback([] { run_coverage(c); });
}

}  // namespace
APPFAB_CLI_COMMAND(71, register_lens_universal);  // after `lens` (70)
}  // namespace appfab::cli
