// Appendix A validation (validation.h).
#include "appfab/optics/validation.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/core/progress.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/plot.h"
#include "appfab/optics/fresnel.h"
#include "appfab/optics/mc.h"
#include "appfab/optics/qd.h"
#include "appfab/optics/rho_table.h"
#include "appfab/optics/rte_slab.h"

namespace appfab::optics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Jensen et al. 2001 eq. (total diffuse reflectance of the classical dipole), per entering power,
// with A from the exact Fresnel moment: A = (1 + F_dr)/(1 - F_dr), F_dr = 2C1(eta).
double dipole_total(double albedo, double eta) {
  const double fdr = fresnel_moment_2c1(eta);
  const double A = (1 + fdr) / (1 - fdr);
  const double s = std::sqrt(3 * (1 - albedo));
  return 0.5 * albedo * (1 + std::exp(-4.0 / 3.0 * A * s)) * std::exp(-s);
}

}  // namespace

void ValidationOptions::validate() const {
  require(!out_dir.empty(), "ValidationOptions.out_dir: must not be empty");
  require(photons >= 1000 && photons <= kMaxMcPhotons, "ValidationOptions.photons", double(photons),
          "must be in [1000, 1e10] (the Monte Carlo limit, optics/mc.h)");
}

nlohmann::json run_validation(const ValidationOptions& o) {
  o.validate();
  make_directories(o.out_dir, "ValidationOptions.out_dir");
  const RhoTable& table = RhoTable::builtin();
  const double eta = table.eta(), norm = rho_exit_normalization(eta);
  nlohmann::json doc;
  doc["format"] = "appfab.optics_validation";
  doc["version"] = 1;
  doc["eta"] = eta;

  // ---- Fig. A.1 left: model error vs albedo, semi-infinite.
  {
    std::vector<double> one_minus, e_dip, e_qd, e_tab;
    nlohmann::json rows = nlohmann::json::array();
    for (double u = -5.525; u <= -0.3; u += 0.1) {  // midway between table nodes (spacing 0.05)
      const double a = 1 - std::pow(10.0, u);
      RteMedium m;
      m.albedo = a;
      m.eta = eta;
      const double exact = RteSolver(m).solve(kInf).diffuse_reflectance;  // R_esc
      const double dip = dipole_total(a, eta);
      const double qd = qd_total(a, 1.0, eta, kInf);
      const double tab = table.rho(a, kInf) * norm;
      one_minus.push_back(1 - a);
      e_dip.push_back(std::fabs(dip / exact - 1));
      e_qd.push_back(std::fabs(qd / exact - 1));
      e_tab.push_back(std::max(1e-9, std::fabs(tab / exact - 1)));
      rows.push_back(
          {{"albedo", a}, {"exact_escape_reflectance", exact}, {"dipole", dip}, {"qd", qd}, {"table", tab}});
    }
    auto mean = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      return s / double(v.size());
    };
    auto maxv = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
    doc["fig_a1_models"] = {
        {"rows", rows},
        {"mean_rel_error", {{"dipole", mean(e_dip)}, {"qd", mean(e_qd)}, {"table", mean(e_tab)}}},
        {"max_rel_error", {{"dipole", maxv(e_dip)}, {"qd", maxv(e_qd)}, {"table", maxv(e_tab)}}}};
    SvgPlot plot("Diffuse reflectance models vs exact transport (semi-infinite, eta = 1.41)", "1 - albedo",
                 "|relative error|");
    plot.set_log_x(true);
    plot.set_log_y(true);
    plot.add({"classical dipole (Jensen 2001, exact A)", one_minus, e_dip, {}, "", false});
    plot.add({"quantized diffusion total (multiple scattering)", one_minus, e_qd, {}, "", false});
    plot.add({"rho table, interpolated between nodes", one_minus, e_tab, {}, "", true});
    plot.write(o.out_dir + "/fig_a1_reflectance_error.svg");
  }

  // ---- Fig. A.1 right: the table from every other node, evaluated at the removed nodes.
  {
    std::vector<double> u, v, f, finf;
    for (int i = 0; i < table.nu(); i += 2) u.push_back(table.u(i));
    for (int j = 0; j < table.nv(); j += 2) v.push_back(table.v(j));
    for (int i = 0; i < table.nu(); i += 2) {
      for (int j = 0; j < table.nv(); j += 2) f.push_back(table.node(i, j));
      finf.push_back(table.node_semi_infinite(i));
    }
    const RhoTable half = RhoTable::from_nodes(eta, u, v, f, finf);
    double sum = 0, worst = 0, sum_fit = 0, worst_fit = 0;
    int n = 0, n_fit = 0;
    std::vector<double> xs, ys;
    for (int i = 1; i < table.nu() - 1; i += 2) {
      double row_worst = 0;
      for (int j = 1; j < table.nv() - 1; j += 2) {
        const double exact = table.node(i, j);
        if (exact < 1e-6) continue;
        const double a = 1 - std::pow(10.0, table.u(i)), tau = std::pow(10.0, table.v(j));
        const double e = std::fabs(half.rho(a, tau) / exact - 1);
        sum += e, ++n, worst = std::max(worst, e), row_worst = std::max(row_worst, e);
        if (a >= 0.9 && tau >= 0.1) sum_fit += e, ++n_fit, worst_fit = std::max(worst_fit, e);
      }
      xs.push_back(std::pow(10.0, table.u(i)));
      ys.push_back(std::max(row_worst, 1e-9));
    }
    doc["fig_a1_holdout"] = {
        {"points", n},
        {"mean_rel_error", sum / n},
        {"max_rel_error", worst},
        {"albedo_ge_0.9_tau_ge_0.1",
         {{"points", n_fit}, {"mean_rel_error", sum_fit / n_fit}, {"max_rel_error", worst_fit}}}};
    SvgPlot plot("rho table from every other node: error at the removed nodes", "1 - albedo",
                 "max |relative error| over optical thickness");
    plot.set_log_x(true);
    plot.set_log_y(true);
    plot.add({"half-resolution table", xs, ys, {}, "", true});
    plot.write(o.out_dir + "/fig_a1_table_holdout.svg");
  }

  // ---- The shipped table at cell centres (both axes midway between nodes) vs a direct solve.
  {
    double sum = 0, worst = 0;
    int n = 0;
    Progress progress("optics validate: table cell centres", std::uint64_t(table.nu() / 2));
    for (int i = 0; i + 1 < table.nu(); i += 2) {
      const double u = 0.5 * (table.u(i) + table.u(i + 1));
      RteMedium m;
      m.albedo = 1 - std::pow(10.0, u);
      m.eta = eta;
      const RteSolver solver(m);
      for (int j = 0; j + 1 < table.nv(); j += 2) {
        const double tau = std::pow(10.0, 0.5 * (table.v(j) + table.v(j + 1)));
        const double exact = solver.solve(tau).diffuse_reflectance / norm;
        if (exact < 1e-6) continue;
        const double e = std::fabs(table.rho(m.albedo, tau) / exact - 1);
        sum += e, ++n, worst = std::max(worst, e);
      }
      progress.advance();
    }
    progress.finish();
    doc["table_cell_centres"] = {{"points", n}, {"mean_rel_error", sum / n}, {"max_rel_error", worst}};
  }

  // ---- Table against Monte Carlo (independent engine), a few nodes.
  {
    nlohmann::json rows = nlohmann::json::array();
    const double pts[][2] = {{0.9, 1.0}, {0.99, 10.0}, {0.99, kInf}};
    for (const auto& p : pts) {
      McSlab slab{{McLayer{p[0], 1.0, 0.0, eta, p[1]}}, 1.0, 1.0};
      McOptions mo;
      mo.photons = o.photons / 4;
      mo.seed = o.seed;
      const McResult r = run_mc(slab, McSource{McSource::kInside}, mo);
      const double mc_rho = (r.diffuse_reflectance - r.unscattered_reflectance) / norm;
      const double tab = table.rho(p[0], p[1]);
      rows.push_back(
          {{"albedo", p[0]},
           {"optical_thickness", std::isfinite(p[1]) ? nlohmann::json(p[1]) : nlohmann::json("inf")},
           {"rho_table", tab},
           {"rho_mc", mc_rho},
           {"rho_mc_stderr", r.diffuse_reflectance_stderr / norm},
           {"z", (tab - mc_rho) / (r.diffuse_reflectance_stderr / norm)},
           {"photons", mo.photons}});
    }
    doc["table_vs_mc"] = rows;
  }

  // ---- The table a measurement of another index gets (RhoTable::for_eta): interpolated in eta between
  // the shipped tables. At the nodes only the eta interpolation separates it from the exact solver;
  // at cell centres (midway in u and v) the table's own interpolation adds to it.
  {
    nlohmann::json rows = nlohmann::json::array();
    const double etas[] = {1.33, 1.38, 1.43, 1.47, 1.52, 1.58};
    Progress progress("optics validate: tables between shipped indices", std::size(etas));
    for (const double e : etas) {
      const RhoTable& t = RhoTable::for_eta(e);
      const double n_e = rho_exit_normalization(e);
      struct Stat {
        double sum = 0, worst = 0;
        int n = 0;
        void add(double x) { sum += x, ++n, worst = std::max(worst, x); }
        nlohmann::json json() const {
          return {{"points", n}, {"mean_rel_error", sum / n}, {"max_rel_error", worst}};
        }
      } nodes, nodes_fit, centres, centres_fit, semi;
      for (int i = 0; i + 1 < t.nu(); i += 4) {
        for (const bool centre : {false, true}) {
          const double u = centre ? 0.5 * (t.u(i) + t.u(i + 1)) : t.u(i);
          RteMedium m;
          m.albedo = u >= 0 ? 0.0 : 1 - std::pow(10.0, u);
          m.eta = e;
          const RteSolver solver(m);
          for (int j = 0; j + 1 < t.nv(); j += 4) {
            const double tau = std::pow(10.0, centre ? 0.5 * (t.v(j) + t.v(j + 1)) : t.v(j));
            const double exact = solver.solve(tau).diffuse_reflectance / n_e;
            if (exact < 1e-6) continue;
            const double err = std::fabs(t.rho(m.albedo, tau) / exact - 1);
            const bool fit = m.albedo >= 0.9 && tau >= 0.1;
            (centre ? centres : nodes).add(err);
            if (fit) (centre ? centres_fit : nodes_fit).add(err);
          }
          if (!centre)
            semi.add(std::fabs(t.rho(m.albedo, kInf) / (solver.solve(kInf).diffuse_reflectance / n_e) - 1));
        }
      }
      rows.push_back({{"eta", e},
                      {"nodes", nodes.json()},
                      {"nodes_albedo_ge_0.9_tau_ge_0.1", nodes_fit.json()},
                      {"cell_centres", centres.json()},
                      {"cell_centres_albedo_ge_0.9_tau_ge_0.1", centres_fit.json()},
                      {"semi_infinite_nodes", semi.json()}});
      progress.advance();
    }
    progress.finish();
    doc["table_for_eta"] = rows;
  }

  // ---- Fig. A.2: QD profiles vs MC profiles.
  {
    struct Case {
      double albedo, sigma_t, d;
    };
    const Case cases[] = {{0.99, 1.0, kInf}, {0.999, 2.0, 5.0}, {0.95, 1.0, 2.0}};
    nlohmann::json rows = nlohmann::json::array();
    int k = 0;
    for (const Case& c : cases) {
      McSlab slab{{McLayer{c.albedo, c.sigma_t, 0.0, eta, c.d}}, 1.0, 1.0};
      McOptions mo;
      mo.photons = o.photons;
      mo.seed = o.seed + 1;
      mo.r_bins = 100;
      mo.r_max_mm = 10.0;
      const McResult r = run_mc(slab, McSource{McSource::kInside}, mo);
      // QD averaged over each annulus (5-point Gauss-Legendre in r, weighted by r).
      const QdGaussians<double> g = qd_gaussians(c.albedo, c.sigma_t, eta, c.d);
      std::vector<double> qd_bin, rel, rr, mcv, mce;
      double sum_rel = 0, worst = 0;
      int n = 0;
      const double dr = mo.r_max_mm / mo.r_bins;
      const double gx[] = {0.0469100770, 0.2307653449, 0.5, 0.7692346551, 0.9530899230};
      const double gw[] = {0.1184634425, 0.2393143352, 0.2844444444, 0.2393143352, 0.1184634425};
      for (int b = 0; b < mo.r_bins; ++b) {
        double num = 0, den = 0;
        for (int q = 0; q < 5; ++q) {
          const double rq = (b + gx[q]) * dr;
          num += gw[q] * rq * g(rq);
          den += gw[q] * rq;
        }
        const double qv = num / den;
        qd_bin.push_back(qv);
        const double rc = r.r_mm[b];
        rr.push_back(rc);
        mcv.push_back(r.R_per_mm2[b]);
        mce.push_back(r.R_stderr[b]);
        if (rc >= 1.0 && rc <= 8.0 && r.R_per_mm2[b] > 0) {  // fitting range (first measurable 0.9 mm, §3.4)
          const double e = qv / r.R_per_mm2[b] - 1;
          rel.push_back(e);
          sum_rel += std::fabs(e), ++n, worst = std::max(worst, std::fabs(e));
        }
      }
      // The fitter matches the profile up to scale (§3.4): the error left after the best common scale.
      double mean_log = 0;
      for (double e : rel) mean_log += std::log1p(e);
      mean_log /= double(rel.size());
      double shape_sq = 0, shape_worst = 0;
      for (double e : rel) {
        const double d = std::log1p(e) - mean_log;
        shape_sq += d * d, shape_worst = std::max(shape_worst, std::fabs(d));
      }
      nlohmann::json ratios = nlohmann::json::object();
      for (double rq : {1.05, 2.05, 4.05, 7.95}) {
        const int b = int(rq / dr);
        ratios[std::to_string(r.r_mm[b]).substr(0, 4)] = qd_bin[b] / r.R_per_mm2[b];
      }
      rows.push_back({{"albedo", c.albedo},
                      {"qd_over_mc_at_r_mm", ratios},
                      {"best_scale_qd_over_mc", std::exp(mean_log)},
                      {"shape_rms_log_error_after_scale", std::sqrt(shape_sq / double(rel.size()))},
                      {"shape_max_log_error_after_scale", shape_worst},
                      {"sigma_t_per_mm", c.sigma_t},
                      {"thickness_mm", std::isfinite(c.d) ? nlohmann::json(c.d) : nlohmann::json("inf")},
                      {"photons", mo.photons},
                      {"fit_range_mm", {1.0, 8.0}},
                      {"mean_abs_rel_error", sum_rel / n},
                      {"max_abs_rel_error", worst},
                      {"mc_diffuse_reflectance", r.diffuse_reflectance},
                      {"qd_total", g.total()},
                      {"mc_photons_per_second", r.photons_per_second}});
      SvgPlot plot("QD vs Monte Carlo profile: albedo " + std::to_string(c.albedo) + ", sigma_t " +
                       std::to_string(c.sigma_t) + "/mm, d " +
                       (std::isfinite(c.d) ? std::to_string(c.d) : "inf") + " mm",
                   "r [mm]", "R(r) [1/mm^2] per entering power");
      plot.set_log_y(true);
      plot.shade_x(1.0, 8.0, "fitting range");
      plot.add({"Monte Carlo", rr, mcv, mce, "", true});
      plot.add({"quantized diffusion", rr, qd_bin, {}, "", false});
      plot.write(o.out_dir + "/fig_a2_profile_" + std::to_string(k++) + ".svg");
    }
    doc["fig_a2_profiles"] = rows;
  }
  write_file_atomic(o.out_dir + "/validation.json", doc.dump(2) + "\n");
  return doc;
}

}  // namespace appfab::optics
