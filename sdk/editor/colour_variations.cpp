#include "appfab/editor/colour_variations.h"

#include <cmath>

#include "appfab/core/error.h"

namespace appfab::editor {

std::vector<std::string> pigment_names(const fit::PigmentSet& pigments) {
  std::vector<std::string> out;
  for (const auto& c : pigments.components)
    if (c != pigments.base) out.push_back(c);
  return out;
}

std::vector<double> full_concentrations(const fit::PigmentSet& pigments, const std::vector<double>& x) {
  const std::vector<std::string> names = pigment_names(pigments);
  if (x.size() != names.size())
    throw Error(ErrorCode::kInvalidArgument, "fractions: " + std::to_string(x.size()) +
                                                 " values given, the pigment set varies " +
                                                 std::to_string(names.size()) + " pigments");
  std::vector<double> c(pigments.components.size(), 0.0);
  double sum = 0.0;
  std::size_t k = 0;
  for (std::size_t p = 0; p < c.size(); ++p) {
    if (pigments.components[p] == pigments.base) continue;
    c[p] = x[k++];
    sum += c[p];
  }
  c[static_cast<std::size_t>(pigments.base_index())] = 1.0 - sum;
  return c;
}

std::vector<double> fractions_of(const fit::PigmentSet& pigments, const recipe::Recipe& recipe) {
  const std::vector<std::string> names = pigment_names(pigments);
  std::vector<double> x(names.size(), 0.0);
  for (const auto& [name, value] : recipe.concentrations) {
    std::size_t k = 0;
    while (k < names.size() && names[k] != name) ++k;
    if (k == names.size())
      throw Error(ErrorCode::kNotFound,
                  "recipe: pigment '" + name + "' is not in the pigment set (or is its base)");
    if (!std::isfinite(value))
      throw Error(ErrorCode::kInvalidArgument, "recipe: pigment '" + name + "': must be a finite number");
    x[k] = value;
  }
  return x;
}

recipe::Recipe with_fractions(const fit::PigmentSet& pigments, const recipe::Recipe& base,
                              const std::vector<double>& x) {
  const std::vector<std::string> names = pigment_names(pigments);
  require(x.size() == names.size(), "with_fractions: one fraction per pigment");
  recipe::Recipe r = base;
  r.concentrations.clear();
  for (std::size_t k = 0; k < names.size(); ++k)
    if (x[k] != 0.0) r.concentrations[names[k]] = x[k];
  return r;
}

bool ColourJacobian::reachable(int axis) const {
  if (axis < 0 || axis > 2) return false;
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  return (j * (v_lab * e) - e).norm() <= 1e-6;
}

ColourJacobian colour_jacobian(const recipe::RecipeColorModel& model, const std::vector<double>& x,
                               double thickness_mm) {
  const fit::PigmentSet& set = model.pigments();
  const std::size_t n = pigment_names(set).size();
  if (x.size() != n)
    throw Error(ErrorCode::kInvalidArgument, "fractions: " + std::to_string(x.size()) +
                                                 " values given, the pigment set varies " +
                                                 std::to_string(n) + " pigments");
  auto lab_at = [&](const std::vector<double>& xx) {
    const color::Lab l = model.lab(full_concentrations(set, xx), thickness_mm);  // P_Lab, §3.7.1
    return Eigen::Vector3d(l.L, l.a, l.b);
  };
  ColourJacobian out;
  const double h = kFiniteDifferenceStep;
  out.step = h;
  out.j.resize(3, static_cast<Eigen::Index>(n));
  const Eigen::Vector3d p0 = lab_at(x);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> xp = x;
    xp[i] += h;
    if (x[i] >= h) {  // central difference
      std::vector<double> xm = x;
      xm[i] -= h;
      out.j.col(static_cast<Eigen::Index>(i)) = (lab_at(xp) - lab_at(xm)) / (2 * h);
    } else {  // forward: the pigment cannot go below 0
      out.j.col(static_cast<Eigen::Index>(i)) = (lab_at(xp) - p0) / h;
    }
  }
  // [U, Σ, V] = svd(J) (§3.7.2), V full so that its trailing columns span the null space (§3.7.3).
  const Eigen::MatrixXd jd = out.j;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(jd, Eigen::ComputeFullU | Eigen::ComputeFullV);
  out.u = svd.matrixU().topLeftCorner(3, 3);
  if (svd.matrixU().cols() < 3) out.u.setIdentity();
  out.singular_values.setZero();
  const Eigen::VectorXd sv = svd.singularValues();
  for (Eigen::Index k = 0; k < sv.size() && k < 3; ++k) out.singular_values[k] = sv[k];
  out.v = svd.matrixV();
  const double smax = out.singular_values[0];
  out.rank = 0;
  for (int k = 0; k < 3; ++k)
    if (smax > 0 && out.singular_values[k] > kRankTolerance * smax && k < static_cast<int>(n)) ++out.rank;
  // V_Lab = V Σ⁻¹ Uᵀ over the kept singular values.
  out.v_lab = Eigen::Matrix<double, Eigen::Dynamic, 3>::Zero(static_cast<Eigen::Index>(n), 3);
  for (int k = 0; k < out.rank; ++k)
    out.v_lab += out.v.col(k) * (out.u.col(k).transpose() / out.singular_values[k]);
  return out;
}

Eigen::VectorXd colour_step(const ColourJacobian& jacobian, const color::Lab& delta_lab) {
  return jacobian.v_lab * Eigen::Vector3d(delta_lab.L, delta_lab.a, delta_lab.b);  // Δc = V_Lab ΔLab
}

}  // namespace appfab::editor
