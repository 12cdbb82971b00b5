// appfab compare — target vs replica (spec §3.9.2, Tables A.1/A.2): F of eq. 3.7, its ρ part and
// the shape distance E of eq. 3.9 per band and summed, ΔE00 of ρ̄, and a figure.
#include <cstdio>

#include "appfab/color/band_colorimeter.h"
#include "appfab/color/band_responses.h"
#include "appfab/color/cie.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/core/error.h"
#include "appfab/editor/shadow_edge.h"
#include "appfab/fit/single.h"
#include "appfab/io/measurement.h"
#include "appfab/recipe/color.h"
#include "appfab/recipe/compare.h"
#include "cli.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

void register_compare(CLI::App& app, Globals&) {
  auto* sub = app.add_subcommand(
      "compare",
      "Compare a replica's measurement with its target's (Tables A.1/A.2: Total, rho, Shape; DE00)");
  static std::string target_path, replica_path, plot_path, edge_path;
  static bool json = false;
  static recipe::CompareOptions options;
  reads(sub->add_option("--target", target_path, "Target measurement (appfab.measurement)")->required());
  reads(sub->add_option("--replica", replica_path, "Replica measurement (appfab.measurement)")->required());
  writes(sub->add_option("--plot", plot_path, "Write the figure (profiles of both, rho bars) as SVG here"));
  writes(sub->add_option(
      "--shadow-edge", edge_path,
      "Write the shadow-edge side by side (target left, replica right; §3.7.3, Fig. 3.9) as PNG"));
  sub->add_option("--illuminant", options.illuminants, "Illuminants of DE00 (repeatable)")
      ->capture_default_str();
  sub->add_option("--thickness-tolerance", options.thickness_tolerance,
                  "Largest relative thickness difference of target and replica")
      ->capture_default_str();
  add_json_flag(sub, json);
  sub->callback([] {
    if (!plot_path.empty() && !(plot_path.size() > 4 && plot_path.substr(plot_path.size() - 4) == ".svg"))
      throw Error(ErrorCode::kInvalidArgument,
                  "--plot = '" + plot_path + "': the figure is written as SVG (.svg)");
    const Measurement t = read_measurement(target_path);
    const Measurement r = read_measurement(replica_path);
    const recipe::Comparison c = recipe::compare_measurements(t, "target '" + target_path + "'", r,
                                                              "replica '" + replica_path + "'", options);
    if (!plot_path.empty()) recipe::write_comparison_svg(plot_path, t, r, c);
    if (!edge_path.empty()) {
      // Each sample's fitted α, σt (§3.5.2) shape its edge; its measured ρ̄ sets the level. Under the
      // first illuminant (the spec's 4700 K lamp by default).
      const fit::ForwardModel model = fit::ForwardModel::at_eta(t.eta);
      auto slab = [&](const Measurement& m) {
        std::vector<double> rho;
        for (const auto& b : m.bands) rho.push_back(b.rho);
        return editor::slab_from_fit(fit::fit_material(model, m, fit::SingleFitOptions{}), model, rho);
      };
      const color::BandColorimeter meter(
          color::default_reconstructor(color::gaussian_band_responses(t.band_centres_nm())),
          color::illuminant(options.illuminants.front()),
          recipe::RecipeColorModel::reflectance_per_rho(t.eta));
      editor::write_png(edge_path, editor::render_side_by_side(slab(t), slab(r), meter, {}).rgb);
    }
    if (json) {
      print_json(recipe::to_json(c));
      return;
    }
    std::printf("target '%s' vs replica '%s'\n", c.target.c_str(), c.replica.c_str());
    std::printf("%10s %9s %9s %11s %11s %11s\n", "band", "rho tgt", "rho rep", "Total", "rho", "Shape");
    for (const auto& b : c.bands)
      std::printf("%7.1f nm %9.5f %9.5f %11.3e %11.3e %11.3e\n", b.centre_nm, b.rho_target, b.rho_replica,
                  b.distance.total, b.distance.rho, b.distance.shape);
    std::printf("%10s %9s %9s %11.3e %11.3e %11.3e\n", "sum", "", "", c.sum.total, c.sum.rho, c.sum.shape);
    for (const auto& cc : c.colour)
      std::printf(
          "DE00 of rho under %s: %.3f (target L* %.2f a* %.2f b* %.2f, replica L* %.2f a* %.2f b* %.2f)\n",
          cc.illuminant.c_str(), cc.delta_e00, cc.target.L, cc.target.a, cc.target.b, cc.replica.L,
          cc.replica.a, cc.replica.b);
    if (!plot_path.empty()) std::printf("wrote %s\n", plot_path.c_str());
    if (!edge_path.empty()) std::printf("wrote %s\n", edge_path.c_str());
  });
}

}  // namespace
APPFAB_CLI_COMMAND(53, register_compare);
}  // namespace appfab::cli
