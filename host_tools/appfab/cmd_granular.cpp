// appfab granular — granular media (spec ch. 5, geometry/granular/README.md, docs/granular.md):
//   granular grain   statistics of one grain by ray tracing (§5.1), an appfab.grain file + a phase plot
//   granular medium  the homogeneous medium of a packing and its §5.2 diffusion parameters
//   granular vpt     volumetric path tracing of a pencil beam in a slab, sphere or closed mesh, with the
//                    diffusion switch (§5.3–5.4)
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "appfab/cam/surface.h"
#include "appfab/core/error.h"
#include "appfab/granular/diffusion.h"
#include "appfab/granular/grain.h"
#include "appfab/granular/grain_file.h"
#include "appfab/granular/vpt.h"
#include "appfab/io/plot.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

using namespace granular;

// An STL's triangles as an indexed solid (vertices welded where their coordinates are equal).
mesh::Solid solid_from_stl(const std::string& path) {
  const std::vector<cam::Triangle> tris = cam::read_stl(path);
  mesh::Solid s;
  std::map<std::array<double, 3>, std::uint32_t> index;
  for (const auto& t : tris) {
    std::array<std::uint32_t, 3> f{};
    for (int k = 0; k < 3; ++k) {
      const auto [it, added] = index.emplace(t.v[std::size_t(k)], std::uint32_t(s.vertices.size()));
      if (added) s.vertices.push_back(t.v[std::size_t(k)]);
      f[std::size_t(k)] = it->second;
    }
    s.faces.push_back(f);
  }
  return s;
}

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

nlohmann::json diffusion_json(const DiffusionParams& p) {
  return {{"sigma_s_reduced_per_mm", p.sigma_s_reduced_per_mm},
          {"sigma_t_reduced_per_mm", p.sigma_t_reduced_per_mm},
          {"albedo_reduced", p.albedo_reduced},
          {"sigma_a_per_mm", p.sigma_a_per_mm},
          {"D_mm", p.D_mm},
          {"sigma_tr_per_mm", p.sigma_tr_per_mm},
          {"z_b_mm", p.z_b_mm},
          {"d_da_mm", p.d_da_mm}};
}

void register_granular(CLI::App& app, Globals&) {
  auto* granular =
      app.add_subcommand("granular", "Granular media (spec ch. 5): grains, media, VPT + diffusion");
  granular->require_subcommand(1);

  // ---- grain
  {
    auto* sub = granular->add_subcommand("grain", "Statistics of one grain by ray tracing (spec §5.1)");
    static std::string shape = "sphere", out, plot_path;
    static GrainOptions o;
    static bool json = false;
    reads(sub->add_option("--shape", shape, "sphere, or a closed binary STL mesh (FILE.stl)"),
          [](const std::string& v) {
            return v == "sphere" ? std::vector<std::string>{} : std::vector<std::string>{v};
          });
    sub->add_option("--ior", o.ior, "Refractive index of the grain (ice 1.31)");
    sub->add_option("--absorption-per-mm", o.absorption_per_mm,
                    "Absorption coefficient inside the grain, 1/mm");
    sub->add_option("--radius-mm", o.radius_mm, "Bounding-sphere radius of the grain, mm");
    sub->add_option("--rays", o.rays, "Rays traced");
    sub->add_option("--seed", o.seed, "Random seed");
    sub->add_option("--bins", o.bins, "Bins of cos(theta) of the phase table");
    sub->add_option("--threads", o.threads, "Threads (0 = all); results do not depend on it");
    writes(sub->add_option("--out", out, "The appfab.grain file (written atomically)")->required());
    writes(sub->add_option("--plot", plot_path, "Also an SVG plot of the phase function per order"));
    add_json_flag(sub, json);
    sub->callback([] {
      if (shape != "sphere") {
        o.mesh = solid_from_stl(shape);
        o.mesh_name = "--shape " + in_quotes(shape);
      }
      const GrainStats s = trace_grain(o);
      OutputFiles outputs;
      write_grain_file(outputs.file(out), s, shape);
      nlohmann::json doc = grain_to_json(s, shape);
      doc.erase("phase_density");
      doc["seconds"] = s.seconds;
      doc["out"] = out;
      if (!plot_path.empty()) {
        SvgPlot plot("Grain phase function (" + shape + ", n = " + std::to_string(o.ior) + ")", "cos(theta)",
                     "p(cos theta) per hit");
        plot.set_log_y(true);
        std::vector<double> x;
        const int bins = int(s.phase_table.size());
        for (int b = 0; b < bins; ++b) x.push_back(-1 + 2 * (b + 0.5) / bins);
        std::vector<double> all(s.phase_table.begin(), s.phase_table.end());
        for (double& v : all) v = std::max(v, 1e-6);
        plot.add({"all orders (normalised)", x, all, {}, "", false});
        for (int p = 0; p < 4; ++p) {
          std::vector<double> y = s.order_phase[std::size_t(p)];
          for (double& v : y) v = std::max(v * bins / 2, 1e-6);  // energy per bin -> per unit cos
          plot.add({"order p = " + std::to_string(p), x, y, {}, "", false});
        }
        plot.write(outputs.file(plot_path));
        doc["plot"] = plot_path;
      }
      outputs.commit();
      if (json) {
        print_json(doc);
      } else {
        std::cout << "hit probability " << s.hit_probability << " ± " << s.hit_probability_stderr
                  << ", albedo " << s.albedo << ", g " << s.g << " (" << s.rays << " rays, " << s.seconds
                  << " s) -> " << out << "\n";
      }
    });
  }

  // ---- medium
  {
    auto* sub =
        granular->add_subcommand("medium", "The homogeneous medium of a packing of grains (spec §5.1–5.2)");
    static std::string grain_path, formula = "void";
    static double packing = 0.6, radius = 0;
    static bool json = false;
    reads(sub->add_option("--grain", grain_path, "An appfab.grain file from 'appfab granular grain'")
              ->required());
    sub->add_option("--packing", packing, "Packing rate f (volume fraction of bounding spheres), (0, 0.74)")
        ->required();
    sub->add_option("--grain-radius-mm", radius,
                    "Bounding radius of the grains, mm (default: the grain file's)");
    sub->add_option("--extinction", formula, "void (3 f P / (4 r (1 - f)), default) | point (3 f P / (4 r))");
    add_json_flag(sub, json);
    sub->callback([] {
      if (formula != "void" && formula != "point")
        throw Error(ErrorCode::kInvalidArgument, "--extinction = '" + formula + "': must be void or point");
      const GrainStats g = read_grain_file(grain_path);
      const double r = radius > 0 ? radius : g.radius_mm;
      require(radius >= 0, "--grain-radius-mm", radius, "must be > 0");
      const Medium m = medium_from_grain(
          g, packing, r,
          formula == "point" ? ExtinctionFormula::kPointTheory : ExtinctionFormula::kVoidCorrected);
      const DiffusionParams p = DiffusionParams::from(m.sigma_t_per_mm, m.albedo, m.phase.mean_cosine());
      const nlohmann::json doc = {{"grain", grain_path},
                                  {"packing", packing},
                                  {"grain_radius_mm", r},
                                  {"extinction", formula},
                                  {"sigma_t_per_mm", m.sigma_t_per_mm},
                                  {"albedo", m.albedo},
                                  {"g", m.phase.mean_cosine()},
                                  {"diffusion", diffusion_json(p)}};
      if (json) {
        print_json(doc);
      } else {
        std::cout << "sigma_t " << m.sigma_t_per_mm << " /mm, albedo " << m.albedo << ", g "
                  << m.phase.mean_cosine() << "; sigma'_t " << p.sigma_t_reduced_per_mm << " /mm, albedo' "
                  << p.albedo_reduced << ", sigma_tr " << p.sigma_tr_per_mm << " /mm, d_DA " << p.d_da_mm
                  << " mm\n";
      }
    });
  }

  // ---- vpt
  {
    auto* sub =
        granular->add_subcommand("vpt", "Volumetric path tracing of a pencil beam (spec §5.1, §5.3–5.4)");
    static std::string shape = "half-space";
    static double sigma_t = 1, albedo = 0.99, g = 0, k = 1, r_max = 10;
    static VptOptions o;
    static bool json = false, da = false, shift = false;
    reads(sub->add_option("--shape", shape, "half-space | slab:THICKNESS_MM | sphere:RADIUS_MM | FILE.stl"),
          [](const std::string& v) {
            return v.ends_with(".stl") ? std::vector<std::string>{v} : std::vector<std::string>{};
          });
    sub->add_option("--sigma-t-per-mm", sigma_t, "Extinction, 1/mm");
    sub->add_option("--albedo", albedo, "Single-scattering albedo in [0, 1]");
    sub->add_option("--g", g, "Henyey-Greenstein anisotropy in (-1, 1)");
    sub->add_option("--photons", o.photons, "Photons");
    sub->add_option("--seed", o.seed, "Random seed");
    sub->add_option("--threads", o.threads, "Threads (0 = all); results do not depend on it");
    sub->add_option("--r-max-mm", r_max, "Radius covered by the radial bins, mm");
    sub->add_option("--r-bins", o.r_bins, "Radial bins");
    sub->add_flag("--da", da, "Switch to the diffusion approximation deep inside (§5.3)");
    sub->add_option("--da-scale", k, "Switch distance k d_DA (k >= 0.25)");
    sub->add_flag("--shift-source", shift, "Move the DA source by g / (sigma_t (1 - g)) (own variant)");
    add_json_flag(sub, json);
    sub->callback([] {
      Shape s = SlabShape{};
      if (shape.rfind("slab:", 0) == 0) {
        s = SlabShape{parse_number(shape.substr(5), "--shape slab:", true)};
      } else if (shape.rfind("sphere:", 0) == 0) {
        s = SphereShape{parse_number(shape.substr(7), "--shape sphere:")};
      } else if (shape.ends_with(".stl")) {
        s = MeshShape::from_solid(solid_from_stl(shape), "--shape " + in_quotes(shape));
      } else if (shape != "half-space") {
        throw Error(ErrorCode::kInvalidArgument,
                    "--shape = '" + shape + "': must be half-space, slab:MM, sphere:MM or a FILE.stl");
      }
      Medium m{sigma_t, albedo, PhaseFunction::henyey_greenstein(g)};
      o.r_max_mm = r_max;
      o.diffusion = {da, k, shift};
      Beam beam;  // from (0, 0, -1) along +z: a mesh must lie across the z axis above z = -1
      const VptResult r = run_vpt(s, m, beam, o);
      const nlohmann::json doc = {{"shape", shape},
                                  {"reflectance", r.reflectance},
                                  {"reflectance_stderr", r.reflectance_stderr},
                                  {"transmittance", r.transmittance},
                                  {"transmittance_stderr", r.transmittance_stderr},
                                  {"absorbed", r.absorbed},
                                  {"high_order_reflectance", r.high_order_reflectance},
                                  {"photons", r.photons},
                                  {"events_per_photon", r.events_per_photon},
                                  {"da_per_photon", r.da_per_photon},
                                  {"d_da_mm", r.d_da_mm},
                                  {"seconds", r.seconds},
                                  {"threads", r.threads_used},
                                  {"r_mm", r.r_mm},
                                  {"R_per_mm2", r.R_per_mm2},
                                  {"R_stderr", r.R_stderr}};
      if (json) {
        print_json(doc);
      } else {
        std::cout << "R " << r.reflectance << " ± " << r.reflectance_stderr << ", T " << r.transmittance
                  << " ± " << r.transmittance_stderr << ", " << r.events_per_photon << " events/photon, "
                  << r.da_per_photon << " DA/photon, " << r.seconds << " s\n";
      }
    });
  }
}

}  // namespace

APPFAB_CLI_COMMAND(85, register_granular);

}  // namespace appfab::cli
