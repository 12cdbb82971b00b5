// Tabulated total diffuse reflectance rho(alpha, sigma_t d) of spec eq. 3.2, the forward model's
// reflectance term, with smooth differentiable interpolation and the inverse lookup rho -> alpha.
//
// Convention (what rho is, precisely)
//   A homogeneous slab of relative index eta (silicone 1.41) in air (index 1 above and below),
//   isotropic scattering with the spec's reduced albedo alpha and optical thickness tau = sigma_t d
//   (reduced sigma_t), smooth Fresnel interfaces on both sides, internal reflections included.
//   A collimated beam of unit power has ENTERED the slab at normal incidence (no entry Fresnel).
//   R_esc = the scattered power that escapes through the top surface (exit Fresnel applied; the
//   unscattered beam reflected by the bottom surface is excluded: it is specular, not diffuse).
//     rho = R_esc / (1 - 2 C1(1/eta))          [1 - 2C1(1/eta) = 0.92166 at eta = 1.41]
//   Why this normalisation: if the light inside is isotropic just below the surface with radiance L_in
//   (the spec's "multiple scattering ... is isotropic", §3.3), the radiance seen from air at any angle
//   theta_o is F_t(theta_o) L_in / eta^2 and R_esc = pi L_in (1 - 2C1(eta)); reciprocity gives
//   eta^2 (1 - 2C1(eta)) = 1 - 2C1(1/eta). Hence rho = pi (L_in / eta^2) / E_in: the "inside to inside"
//   reflectance of eq. 3.2 counted in basic radiance L / n^2, and it is exactly the quantity that the
//   calibration eq. 3.6, rho = rho_c / (F_t(0) F_t(45)) * L_s / L_c, measures:
//   L_s(0) = (E cos45 / pi) F_t(45) F_t(0) rho. A white semi-infinite slab has rho = 1/0.92166 = 1.085.
//   (The plain ratio of inside fluxes pi L_in / E_in is eta^2 rho; escape_reflectance() gives R_esc.)
//
// Table and interpolation
//   Nodes: u = log10(1 - alpha) from -6 to 0 (alpha = 0 ... 0.999999, 20 per decade: dense where the
//   materials live, 0.99-0.99999) and v = log10(tau) from -3 to 5 (20 per decade), plus a semi-infinite
//   row. Values from the discrete-ordinates solver (rte_slab.h, 24 Gauss points per angular panel,
//   relative error < 1e-6), written by `appfab optics table build`. Interpolation: bicubic Hermite
//   patches with node derivatives from natural cubic splines along each axis (C1, 4th order), in
//   (u, v). tau > 1e5 uses the semi-infinite row (equal to 1e-12 there); tau < 1e-3 scales the
//   tau = 1e-3 value linearly (thin-slab limit rho ∝ tau); alpha above 1 - 1e-6 extrapolates linearly in u.
//   rho<T>() is templated for ceres::Jet (derivatives w.r.t. albedo and optical thickness).
//   albedo_from_rho(rho, tau): the albedo in [0, 1 - 1e-6] with rho(albedo, tau) = rho (rho is
//   monotone in albedo), to 1e-12 in u: the fitter's initial guess (§3.5.2).
//   Errors: Error(kInvalidArgument) for albedo outside [0, 1), tau <= 0 or NaN, or a rho outside the
//   table's range at that tau (message names the value and the range); Error(kFormat / kIo) naming the
//   file for a missing, malformed or newer table file.
//
// The table for a measurement's index (for_eta)
//   rho depends on eta through the Fresnel interfaces (0.606 at eta 1.41 but 0.588 at 1.47 for
//   alpha 0.985, tau 45), so every caller takes the table for its measurement's eta:
//   RhoTable::for_eta(eta), eta in [1, 3]:
//     - eta within 1e-9 of a shipped index (shipped_etas(): 1.30 1.35 1.41 1.45 1.50 1.55 1.60,
//       data/optics/rho_table_eta<eta>.json, all on the grid above): that table, loaded once;
//     - eta inside [1.30, 1.60]: the shipped tables' node values interpolated in eta (cubic Lagrange
//       through the 4 nearest indices), then the same bicubic patches. Against the exact solver at
//       eta 1.33 ... 1.58 (appfab optics validate, "table_for_eta"; docs/optics.md): relative error
//       at most 1.8e-5 (mean 1.7e-6) over the whole grid, 3e-6 for albedo >= 0.9 and tau >= 0.1
//       (the spec's target for the table: 3e-4). Cost: four table files read once (~0.1 s);
//     - outside: built with the exact solver on the shipped grid (RhoTable::build: 11-15 s of CPU,
//       a progress line), once per process, kept in memory only.
//   Each table is made once per process and kept (thread-safe); the reference stays valid until exit.
//   The returned table's eta() is the requested eta.
#pragma once

#include <ceres/jet.h>

#include <cmath>
#include <string>
#include <vector>

#include "appfab/optics/qd.h"

namespace appfab {
class BlockExecutor;
}

namespace appfab::optics {

// 1 - 2 C1(1/eta): hemispherical Fresnel transmittance from outside (rho = R_esc / this).
double rho_exit_normalization(double eta);

struct RhoTableSpec {
  double eta = 1.41;
  double u_min = -6, u_max = 0, u_step = 0.05;  // log10(1 - albedo)
  double v_min = -3, v_max = 5, v_step = 0.05;  // log10(optical thickness)
  int quadrature_points = 24;
  void validate() const;
};

// How RhoTable::build runs (the table does not depend on it).
//   executor: nullptr = this process's threads; an MPI executor spreads the albedo rows (the blocks of
//     core/blocks.h) over the job's processes. threads: per process, 0 = all cores.
//   checkpoint_path: when not empty, the rows finished so far are written there (atomically, by the lead
//     process) after every wave of rows, and a build that finds the file resumes from it: the file
//     (format appfab.rho_table_checkpoint, docs/formats.md) must name the same spec (eta, grid, quadrature)
//     or the build stops with Error(kInvalidArgument) naming the file and the field that differs. The
//     caller removes the file once the table is saved.
struct RhoBuildOptions {
  const BlockExecutor* executor = nullptr;
  int threads = 0;
  std::string checkpoint_path;
  void validate() const;
};

class RhoTable {
 public:
  static const RhoTable& builtin();  // eta = 1.41, data/optics/rho_table_eta1.41.json, loaded once
  // The table for relative index eta in [1, 3] (see "The table for a measurement's index" above).
  static const RhoTable& for_eta(double eta);
  // The indices with a shipped table, ascending, and the file of one of them.
  static const std::vector<double>& shipped_etas();
  static std::string shipped_path(double eta);
  static RhoTable load(const std::string& path);
  // Computes every node with RteSolver (seconds); shows a Progress line.
  static RhoTable build(const RhoTableSpec& spec);
  static RhoTable build(const RhoTableSpec& spec, const RhoBuildOptions& how);
  void save(const std::string& path, const std::string& command) const;  // atomic
  // A table from node values (row-major nu x nv, uniform grids u, v): validation and tests.
  static RhoTable from_nodes(double eta, std::vector<double> u, std::vector<double> v,
                             std::vector<double> rho, std::vector<double> rho_semi_infinite);

  double eta() const { return eta_; }
  template <typename T>
  T rho(const T& albedo, const T& optical_thickness) const;
  double albedo_from_rho(double rho, double optical_thickness) const;
  // R_esc = rho * rho_exit_normalization(eta): the escaping fraction itself.
  double escape_reflectance(double albedo, double optical_thickness) const;

  // Grid access (validation, plots).
  int nu() const { return int(u_.size()); }
  int nv() const { return int(v_.size()); }
  double u(int i) const { return u_[i]; }
  double v(int j) const { return v_[j]; }
  double node(int i, int j) const { return f_[idx(i, j)]; }
  double node_semi_infinite(int i) const { return finf_[i]; }

 private:
  void prepare();  // node derivatives
  std::size_t idx(int i, int j) const { return std::size_t(i) * v_.size() + std::size_t(j); }
  int cell(const std::vector<double>& g, double x) const;
  template <typename T>
  T patch(int i, int j, const T& tu, const T& tv) const;
  template <typename T>
  T semi_infinite(const T& u) const;
  template <typename T>
  T at_uv(const T& u, const T& v) const;

  double eta_ = 1.41;
  int quadrature_points_ = 0;
  std::string provenance_;
  std::vector<double> u_, v_;
  std::vector<double> f_, fu_, fv_, fuv_;  // nu x nv
  std::vector<double> finf_, finf_u_;      // nu
};

// ---------------------------------------------------------------------------------------------------
namespace detail {
void validate_rho_arguments(double albedo, double optical_thickness);
// Cubic Hermite basis on [0, 1].
template <typename T>
void hermite(const T& t, T& h00, T& h10, T& h01, T& h11) {
  const T t2 = t * t, t3 = t2 * t;
  h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
  h10 = t3 - 2.0 * t2 + t;
  h01 = -2.0 * t3 + 3.0 * t2;
  h11 = t3 - t2;
}
}  // namespace detail

template <typename T>
T RhoTable::patch(int i, int j, const T& tu, const T& tv) const {
  const double du = u_[i + 1] - u_[i], dv = v_[j + 1] - v_[j];
  T a0, a1, b0, b1, c0, c1, d0, d1;
  detail::hermite(tu, a0, b0, a1, b1);  // u basis: value 0, slope 0, value 1, slope 1
  detail::hermite(tv, c0, d0, c1, d1);
  const std::size_t k00 = idx(i, j), k01 = idx(i, j + 1), k10 = idx(i + 1, j), k11 = idx(i + 1, j + 1);
  auto corner = [&](std::size_t k, const T& bu_val, const T& bu_der, const T& bv_val, const T& bv_der) {
    return bu_val * bv_val * f_[k] + bu_der * bv_val * (du * fu_[k]) + bu_val * bv_der * (dv * fv_[k]) +
           bu_der * bv_der * (du * dv * fuv_[k]);
  };
  return corner(k00, a0, b0, c0, d0) + corner(k01, a0, b0, c1, d1) + corner(k10, a1, b1, c0, d0) +
         corner(k11, a1, b1, c1, d1);
}

template <typename T>
T RhoTable::semi_infinite(const T& u) const {
  const double ud = detail::value_of(u);
  if (ud < u_.front()) return finf_[0] + finf_u_[0] * (u - u_.front());
  const int i = cell(u_, ud);
  const double du = u_[i + 1] - u_[i];
  const T t = (u - u_[i]) / du;
  T h00, h10, h01, h11;
  detail::hermite(t, h00, h10, h01, h11);
  return h00 * finf_[i] + h10 * (du * finf_u_[i]) + h01 * finf_[i + 1] + h11 * (du * finf_u_[i + 1]);
}

template <typename T>
T RhoTable::at_uv(const T& u, const T& v) const {
  const double ud = detail::value_of(u);
  if (ud < u_.front()) {  // albedo beyond the table: linear in u from the edge
    const T edge = at_uv(T(u_.front()) + 0.0 * u, v);
    // slope d rho / du at the edge along u, from the first cell's Hermite patch at t = 0
    const double vd = detail::value_of(v);
    const int j = cell(v_, vd);
    const T tv = (v - v_[j]) / (v_[j + 1] - v_[j]);
    T c0, d0, c1, d1;
    detail::hermite(tv, c0, d0, c1, d1);
    const double dv = v_[j + 1] - v_[j];
    const T slope = c0 * fu_[idx(0, j)] + d0 * (dv * fuv_[idx(0, j)]) + c1 * fu_[idx(0, j + 1)] +
                    d1 * (dv * fuv_[idx(0, j + 1)]);
    return edge + slope * (u - u_.front());
  }
  const int i = cell(u_, ud), j = cell(v_, detail::value_of(v));
  return patch(i, j, (u - u_[i]) / (u_[i + 1] - u_[i]), (v - v_[j]) / (v_[j + 1] - v_[j]));
}

template <typename T>
T RhoTable::rho(const T& albedo, const T& optical_thickness) const {
  using std::log10;
  const double tau = detail::value_of(optical_thickness);
  detail::validate_rho_arguments(detail::value_of(albedo), tau);
  const T u = log10(1.0 - albedo);
  if (tau >= std::pow(10.0, v_.back())) return semi_infinite(u);
  const double tau_min = std::pow(10.0, v_.front());
  if (tau < tau_min) return at_uv(u, T(v_.front())) * (optical_thickness / tau_min);
  return at_uv(u, T(log10(optical_thickness)));
}

}  // namespace appfab::optics
