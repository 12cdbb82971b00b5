#include "appfab/editor/translucency.h"

#include <cmath>

#include "appfab/core/error.h"

namespace appfab::editor {

double mean_sigma_t_per_mm(const fit::PigmentSet& pigments, const std::vector<double>& c) {
  double sum = 0.0;
  for (std::size_t b = 0; b < pigments.num_bands(); ++b)
    sum += pigments.mix(c, b).sigma_t_per_mm();  // eq. 3.13
  return sum / static_cast<double>(pigments.num_bands());
}

Eigen::VectorXd mean_sigma_t_gradient(const fit::PigmentSet& pigments) {
  const auto mean_t = [&](std::size_t p) {
    double s = 0.0;
    for (std::size_t b = 0; b < pigments.num_bands(); ++b)
      s += pigments.sigma_s_per_mm[p][b] + pigments.sigma_a_per_mm[p][b];
    return s / static_cast<double>(pigments.num_bands());
  };
  const std::size_t base = static_cast<std::size_t>(pigments.base_index());
  Eigen::VectorXd g(static_cast<Eigen::Index>(pigment_names(pigments).size()));
  Eigen::Index k = 0;
  for (std::size_t p = 0; p < pigments.components.size(); ++p)
    if (p != base) g[k++] = mean_t(p) - mean_t(base);
  return g;
}

namespace {
// Sign so that the largest-magnitude component is positive (deterministic directions).
Eigen::VectorXd signed_canonically(Eigen::VectorXd v) {
  Eigen::Index i = 0;
  v.cwiseAbs().maxCoeff(&i);
  if (v[i] < 0) v = -v;
  return v;
}
}  // namespace

TranslucencyBasis translucency_basis(const ColourJacobian& jacobian, const fit::PigmentSet& pigments,
                                     const std::vector<double>& x) {
  const Eigen::Index n = static_cast<Eigen::Index>(pigment_names(pigments).size());
  if (static_cast<Eigen::Index>(x.size()) != n || jacobian.v.rows() != n || jacobian.v.cols() != n)
    throw Error(ErrorCode::kInvalidArgument,
                "translucency_basis: the Jacobian and fractions must match the "
                "pigment set's " +
                    std::to_string(n) + " pigments");
  TranslucencyBasis out;
  out.gradient = mean_sigma_t_gradient(pigments);
  const Eigen::Index k = n - jacobian.rank;
  out.null_dimension = static_cast<int>(k);
  const std::string count = std::to_string(n) + " pigment" + (n == 1 ? "" : "s") + " (colour rank " +
                            std::to_string(jacobian.rank) + ") leave " + std::to_string(k) +
                            " colour-neutral direction" + (k == 1 ? "" : "s");
  if (k == 0) {
    const std::string none = count + ": no translucency variation without changing colour; ";
    out.t_reason = none + "T needs " + std::to_string(jacobian.rank + 1) + " pigments";
    out.s_reason = none + "S needs " + std::to_string(jacobian.rank + 2) + " pigments";
    out.r_reason = none + "R needs " + std::to_string(jacobian.rank + 3) + " pigments";
    return out;
  }
  const Eigen::MatrixXd vt = jacobian.v.rightCols(k);  // V_t, the null space of J (§3.7.3)
  const Eigen::Map<const Eigen::VectorXd> c(x.data(), n);
  const Eigen::VectorXd g = out.gradient;
  const Eigen::VectorXd gn = vt * (vt.transpose() * g);  // g projected onto N
  Eigen::MatrixXd sr_space;                              // orthonormal basis of N ∩ g⊥
  if (gn.norm() <= 1e-9 * g.norm() || g.norm() == 0.0) {
    out.t_reason =
        "<sigma_t> cannot change without changing colour with these pigments (its gradient is "
        "orthogonal to the colour-neutral directions)";
    sr_space = vt;
  } else {
    const Eigen::VectorXd ghat = gn / gn.norm();
    // V_t T = C in the least-squares sense, then its part off S and R: ±ĝ_N (header).
    const Eigen::VectorXd t_ls = vt * (vt.transpose() * c);
    Eigen::VectorXd t = ghat * ghat.dot(t_ls);
    if (t.norm() <= 1e-12 * (c.norm() + 1e-300)) t = ghat;  // C has no part along ĝ_N: orient by g
    out.t = t / t.norm();
    const Eigen::MatrixXd q = vt - ghat * (ghat.transpose() * vt);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(q, Eigen::ComputeThinU);
    const Eigen::VectorXd sv = svd.singularValues();
    Eigen::Index keep = 0;
    while (keep < sv.size() && sv[keep] > 1e-9) ++keep;
    sr_space = svd.matrixU().leftCols(keep);
  }
  // Stable order: Gram–Schmidt of the projected V_t columns (the SVD's order is not unique).
  std::vector<Eigen::VectorXd> basis;
  for (Eigen::Index col = 0; col < vt.cols() && basis.size() < 2; ++col) {
    Eigen::VectorXd v = sr_space * (sr_space.transpose() * vt.col(col));
    for (const auto& b : basis) v -= b * b.dot(v);
    if (v.norm() > 1e-9) basis.push_back(signed_canonically(v / v.norm()));
  }
  const int needed = jacobian.rank + (out.t ? 1 : 0);
  if (basis.size() >= 1)
    out.s = basis[0];
  else
    out.s_reason =
        count + (out.t ? " (T only)" : "") + ": S needs " + std::to_string(needed + 1) + " pigments";
  if (basis.size() >= 2)
    out.r = basis[1];
  else
    out.r_reason = count + (out.s ? (out.t ? " (T, S)" : " (S)") : "") + ": R needs " +
                   std::to_string(needed + 2) + " pigments";
  return out;
}

}  // namespace appfab::editor
