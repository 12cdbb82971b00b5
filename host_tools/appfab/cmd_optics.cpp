// appfab optics mc|rho|profile|table build|validate — forward optics: Monte Carlo transport, the ρ table
// (eq. 3.2), the quantized-diffusion profile (eq. 3.1) and the validation figures of Appendix A.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "appfab/core/blocks.h"
#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/plot.h"
#include "appfab/optics/mc.h"
#include "appfab/optics/qd.h"
#include "appfab/optics/rho_table.h"
#include "appfab/optics/rte_slab.h"
#include "appfab/optics/validation.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

double parse_length(const std::string& text, const char* name) {
  return parse_number(text, std::string("--") + name, /*allow_inf=*/true);
}

nlohmann::json number_or_inf(double x) {
  if (std::isfinite(x)) return x;
  return "inf";
}

std::vector<double> parse_list(const std::string& text, const char* name) {
  return parse_numbers(text, std::string("--") + name);
}

void register_optics(CLI::App& app, Globals&) {
  auto* optics = app.add_subcommand("optics", "Forward optics: Monte Carlo, rho table, QD profile");
  optics->require_subcommand(1);

  // ---- mc
  {
    auto* sub =
        optics->add_subcommand("mc", "Monte Carlo transport in a homogeneous slab in air (pencil beam)");
    static double albedo = 0.9, g = 0, eta = 1.41, incidence = 0, r_max = 10;
    static std::string thickness = "inf", source = "pencil";
    static std::uint64_t photons = 100000, seed = 1;
    static int threads = 0, r_bins = 0;
    static bool json = false;
    static std::string mc_out;
    sub->add_option("--albedo", albedo, "Single-scattering albedo in [0, 1]")->required();
    sub->add_option("--g", g, "Henyey-Greenstein anisotropy in (-1, 1)");
    sub->add_option("--eta", eta, "Slab refractive index (ambient is 1)");
    sub->add_option("--optical-thickness", thickness, "sigma_t d, or 'inf' (sigma_t = 1/mm)");
    sub->add_option("--photons", photons, "Photon packets");
    sub->add_option("--seed", seed, "Random seed");
    sub->add_option("--incidence-deg", incidence, "Incidence angle from the normal, degrees");
    sub->add_option("--threads", threads, "Threads (0 = all); results do not depend on it");
    sub->add_option("--source", source, "pencil | disk | inside")
        ->check(CLI::IsMember({"pencil", "disk", "inside"}));
    sub->add_option("--r-bins", r_bins, "Radial bins for R(r), T(r) (0 = none in the output)");
    sub->add_option("--r-max-mm", r_max, "Radius covered by the bins, mm");
    writes(sub->add_option(
        "--out", mc_out,
        "Also write the result (appfab.mc_result: the tallies alone, no timings) to this file"));
    add_json_flag(sub, json);
    sub->callback([] {
      require(r_bins >= 0, "--r-bins", r_bins, "must be >= 0 (0 = no radial tallies in the output)");
      optics::McSlab slab{
          {optics::McLayer{albedo, 1.0, g, eta, parse_length(thickness, "optical-thickness")}}, 1.0, 1.0};
      optics::McSource src;
      src.kind = source == "disk"     ? optics::McSource::kDisk
                 : source == "inside" ? optics::McSource::kInside
                                      : optics::McSource::kPencil;
      src.incidence_deg = incidence;
      optics::McOptions opt;
      opt.photons = photons;
      opt.seed = seed;
      opt.threads = threads;
      opt.r_bins = r_bins > 0 ? r_bins : 1;
      opt.r_max_mm = r_max;
      const BlockExecutor& executor = process_executor();  // this process, or the MPI job (--mpi)
      opt.executor = &executor;
      const optics::McResult r = optics::run_mc(slab, src, opt);
      nlohmann::json doc = {{"specular_reflectance", r.specular_reflectance},
                            {"diffuse_reflectance", r.diffuse_reflectance},
                            {"diffuse_reflectance_stderr", r.diffuse_reflectance_stderr},
                            {"unscattered_reflectance", r.unscattered_reflectance},
                            {"transmittance", r.transmittance},
                            {"transmittance_stderr", r.transmittance_stderr},
                            {"unscattered_transmittance", r.unscattered_transmittance},
                            {"absorbed", r.absorbed},
                            {"photons", r.photons},
                            {"threads", r.threads_used},
                            {"seed", seed},
                            {"photons_per_second", r.photons_per_second}};
      if (r_bins > 0) {
        doc["r_mm"] = r.r_mm;
        doc["R_per_mm2"] = r.R_per_mm2;
        doc["R_stderr"] = r.R_stderr;
        doc["T_per_mm2"] = r.T_per_mm2;
        doc["T_stderr"] = r.T_stderr;
      }
      executor.on_lead([&] {  // the lead process alone writes and prints
        if (!mc_out.empty()) {
          // The file holds what the seed and the problem determine: no throughput, no thread count, so
          // runs on any number of threads and processes write the same bytes.
          nlohmann::json file = doc;
          file.erase("photons_per_second");
          file.erase("threads");
          file["format"] = "appfab.mc_result";
          file["version"] = 1;
          file["albedo"] = albedo;
          file["g"] = g;
          file["eta"] = eta;
          file["optical_thickness"] = number_or_inf(slab.layers[0].thickness_mm);
          file["incidence_deg"] = incidence;
          file["source"] = source;
          write_file_atomic(mc_out, file.dump(2) + "\n");
        }
        if (json) {
          print_json(doc);
        } else {
          std::cout << "specular " << r.specular_reflectance << "\ndiffuse reflectance "
                    << r.diffuse_reflectance << " ± " << r.diffuse_reflectance_stderr << "\ntransmittance "
                    << r.transmittance << " ± " << r.transmittance_stderr << "\nabsorbed " << r.absorbed
                    << "\nphotons/s " << r.photons_per_second << "\n";
        }
        return std::string();
      });
    });
  }

  // ---- rho
  {
    auto* sub =
        optics->add_subcommand("rho", "Diffuse reflectance rho(albedo, sigma_t d) from the table (eq. 3.2)");
    static double albedo = 0.99, eta = 1.41;
    static std::string thickness = "inf", table_path;
    static bool json = false, exact = false;
    sub->add_option("--albedo", albedo, "Reduced albedo in [0, 1)")->required();
    sub->add_option("--optical-thickness", thickness, "Reduced sigma_t d, or 'inf'")->required();
    sub->add_option("--eta", eta,
                    "Relative index: the shipped table, one interpolated between the shipped ones "
                    "(1.30-1.60) or one built with the exact solver (see docs/optics.md)");
    reads(sub->add_option("--table", table_path, "A table file from 'appfab optics table build'"));
    sub->add_flag("--exact", exact, "Also solve the transport problem directly (rho_exact)");
    add_json_flag(sub, json);
    sub->callback([] {
      const double tau = parse_length(thickness, "optical-thickness");
      optics::RhoTable loaded;
      const optics::RhoTable* table = nullptr;
      if (!table_path.empty()) {
        loaded = optics::RhoTable::load(table_path);
        table = &loaded;
      } else {
        table = &optics::RhoTable::for_eta(eta);
      }
      require(std::fabs(table->eta() - eta) < 1e-9, "eta", eta,
              "differs from the table's eta = " + std::to_string(table->eta()) +
                  " (build one with 'appfab optics table build --eta N --out FILE' and pass --table)");
      const double rho = table->rho(albedo, tau);
      nlohmann::json doc = {{"rho", rho},
                            {"albedo", albedo},
                            {"optical_thickness", number_or_inf(tau)},
                            {"eta", table->eta()},
                            {"escape_reflectance", rho * optics::rho_exit_normalization(table->eta())}};
      if (exact) {
        optics::RteMedium m;
        m.albedo = albedo;
        m.eta = table->eta();
        doc["rho_exact"] =
            optics::RteSolver(m).solve(tau).diffuse_reflectance / optics::rho_exit_normalization(m.eta);
      }
      if (json) {
        print_json(doc);
      } else {
        std::cout << "rho " << rho << "\n";
      }
    });
  }

  // ---- profile
  {
    auto* sub = optics->add_subcommand("profile", "Quantized-diffusion profile R_d(r) (eq. 3.1), 1/mm^2");
    static double albedo = 0.99, sigma_t = 1, eta = 1.41;
    static std::string thickness = "inf", radii = "1,2,5", plot_path;
    static bool json = false;
    sub->add_option("--albedo", albedo, "Reduced albedo in (0, 1)")->required();
    sub->add_option("--sigma-t-per-mm", sigma_t, "Reduced extinction, 1/mm")->required();
    sub->add_option("--thickness-mm", thickness, "Slab thickness in mm, or 'inf'");
    sub->add_option("--eta", eta, "Relative index");
    sub->add_option("--r-mm", radii, "Comma-separated radii in mm")->required();
    writes(sub->add_option("--plot", plot_path,
                           "Also write an SVG plot of R(r) from 0.1 mm to the largest radius"));
    add_json_flag(sub, json);
    sub->callback([] {
      const std::vector<double> r = parse_list(radii, "r-mm");
      const double d = parse_length(thickness, "thickness-mm");
      const std::vector<double> R = optics::qd_profile(albedo, sigma_t, eta, d, r);
      const double total = optics::qd_total(albedo, sigma_t, eta, d);
      // JSON has no NaN: a non-finite result would print as null with exit 0.
      bool finite = std::isfinite(total);
      for (double v : R) finite = finite && std::isfinite(v);
      if (!finite)
        throw Error(ErrorCode::kNumerical, "optics profile: the QD profile is not finite at albedo = " +
                                               nlohmann::json(albedo).dump() +
                                               ", --sigma-t-per-mm = " + nlohmann::json(sigma_t).dump());
      nlohmann::json doc = {{"r_mm", r},
                            {"R", R},
                            {"total", total},
                            {"albedo", albedo},
                            {"sigma_t_per_mm", sigma_t},
                            {"thickness_mm", number_or_inf(d)},
                            {"eta", eta}};
      if (!plot_path.empty()) {
        const double r_hi = *std::max_element(r.begin(), r.end());
        require(r_hi > 0.1, "r-mm", r_hi, "the plot needs a radius > 0.1 mm");
        std::vector<double> x, y;
        for (int i = 0; i <= 200; ++i) x.push_back(0.1 + (r_hi - 0.1) * i / 200.0);
        y = optics::qd_profile(albedo, sigma_t, eta, d, x);
        SvgPlot plot("Quantized-diffusion profile (eq. 3.1)", "r [mm]", "R_d(r) [1/mm^2] per entering power");
        plot.set_log_y(true);
        plot.add({"albedo " + std::to_string(albedo) + ", sigma_t " + std::to_string(sigma_t) + "/mm, d " +
                      thickness + " mm",
                  x,
                  y,
                  {},
                  "",
                  false});
        plot.add({"requested radii", r, R, {}, "", true});
        plot.write(plot_path);
        doc["plot"] = plot_path;
      }
      if (json) {
        print_json(doc);
      } else {
        for (std::size_t i = 0; i < r.size(); ++i) std::cout << r[i] << " " << R[i] << "\n";
      }
    });
  }

  // ---- table build
  {
    auto* table = optics->add_subcommand("table", "The rho table file");
    table->require_subcommand(1);
    auto* sub = table->add_subcommand("build", "Regenerate the rho table for an index (seconds)");
    static optics::RhoTableSpec spec;
    static optics::RhoBuildOptions how;
    static std::string out;
    sub->add_option("--eta", spec.eta, "Relative index of the slab (in air)");
    writes(sub->add_option("--out", out, "Output file (written atomically)")->required());
    sub->add_option("--quadrature-points", spec.quadrature_points, "Gauss points per angular panel");
    sub->add_option("--u-step", spec.u_step, "Node spacing in log10(1 - albedo)");
    sub->add_option("--v-step", spec.v_step, "Node spacing in log10(optical thickness)");
    sub->add_option("--threads", how.threads,
                    "Threads per process (0 = all); the table does not depend on it");
    writes(sub->add_option(
        "--checkpoint", how.checkpoint_path,
        "Keep the finished rows in this file and resume from it (removed when the table is written)"));
    sub->callback([] {
      if (!how.checkpoint_path.empty() && std::filesystem::path(how.checkpoint_path).lexically_normal() ==
                                              std::filesystem::path(out).lexically_normal())
        throw Error(ErrorCode::kInvalidArgument,
                    "--checkpoint = '" + how.checkpoint_path + "': must not be the --out file");
      std::ostringstream cmd;
      cmd << "appfab optics table build --eta " << spec.eta << " --quadrature-points "
          << spec.quadrature_points << " --u-step " << spec.u_step << " --v-step " << spec.v_step << " --out "
          << std::filesystem::path(out).filename().string();
      const BlockExecutor& executor = process_executor();  // this process, or the MPI job (--mpi)
      how.executor = &executor;
      const optics::RhoTable t = optics::RhoTable::build(spec, how);
      executor.on_lead([&] {  // written once, by the lead process, after every row is in
        t.save(out, cmd.str());
        if (!how.checkpoint_path.empty()) std::filesystem::remove(how.checkpoint_path);
        std::cerr << "wrote " << out << " (" << t.nu() << " x " << t.nv() << " nodes + semi-infinite row)\n";
        return std::string();
      });
    });
  }

  // ---- validate
  {
    auto* sub = optics->add_subcommand("validate", "Appendix A validation: Fig. A.1 / A.2 plots and tables");
    static std::string out = "docs/optics";
    static std::uint64_t photons = 2000000;
    static bool json = false;
    writes(sub->add_option("--out", out, "Output folder for the SVG plots and validation.json"));
    sub->add_option("--photons", photons, "Photons per Monte Carlo profile");
    add_json_flag(sub, json);
    sub->callback([] {
      optics::ValidationOptions o;
      o.out_dir = out;
      o.photons = photons;
      OutputFiles written;  // a folder this run creates goes again should it fail
      written.folder(out, "--out");
      const nlohmann::json doc = optics::run_validation(o);
      written.commit();
      if (json) {
        print_json(doc);
      } else {
        std::cout << doc.dump(2) << "\n";
      }
    });
  }
}

}  // namespace
APPFAB_CLI_COMMAND(40, register_optics);
}  // namespace appfab::cli
