// Colour variations of a recipe (spec §3.7.2): the Jacobian J_{c→Lab} of P_Lab (recipe/color.h) by
// finite differences, its SVD [U, Σ, V] = svd(J), the pseudo-inverse V_Lab = V Σ⁻¹ Uᵀ and the
// concentration change Δc = V_Lab ΔLab that moves the colour by ΔLab to first order.
//
// Contract
//   The editor's variables are the pigment fractions x (weight fraction of the cured sample, the
//   components of the PigmentSet without its base, in components order: pigment_names()); the base is
//   the remainder 1 − Σx (fit::PigmentSet::concentration_vector). full_concentrations() builds the
//   full vector without range checks (a variation may propose a negative fraction; gamut.h judges it).
//   colour_jacobian(model, x, d): J is 3 × n (rows L*, a*, b*; per unit weight fraction) at thickness
//   d (mm, > 0 or +inf). Column i is a central difference (P(x + h eᵢ) − P(x − h eᵢ)) / 2h where
//   xᵢ ≥ h, else the forward difference (P(x + h eᵢ) − P(x)) / h (a pigment at 0 cannot go below it),
//   with h = kFiniteDifferenceStep = 1e-6 (weight fraction; 10⁻³ of the 10⁻³ fractions recipes use, so
//   the truncation error h·|∂²P| stays far below 10⁻³ ΔE while rounding, ~10⁻¹⁴·100/h, is 10⁻⁶ ΔE).
//   The SVD is Eigen's JacobiSVD with the full V (n × n). Singular values below
//   kRankTolerance · σ_max (1e-9) count as zero: `rank` is the number kept (≤ min(3, n)); V_Lab (n × 3)
//   inverts only those. With rank < 3 some Lab direction cannot be reached with these pigments:
//   reachable(axis) says which (colour_step() of an unreachable axis is reported by the editor as an
//   unavailable variation, never faked).
//   Errors: Error(kInvalidArgument) when x has the wrong length; the colour model's errors (ρ table
//   range, concentrations) pass through.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "appfab/color/colorimetry.h"
#include "appfab/fit/pigments.h"
#include "appfab/recipe/color.h"
#include "appfab/recipe/recipe.h"

namespace appfab::editor {

inline constexpr double kFiniteDifferenceStep = 1e-6;  // weight fraction (above)
inline constexpr double kRankTolerance = 1e-9;         // relative to the largest singular value

// The pigments the editor varies: the set's components without the base, in components order.
std::vector<std::string> pigment_names(const fit::PigmentSet& pigments);
// x (pigment_names() order) -> the full concentration vector, base = 1 − Σx; no range checks.
std::vector<double> full_concentrations(const fit::PigmentSet& pigments, const std::vector<double>& x);
// The recipe's fractions in pigment_names() order (0 for pigments it does not list). Error(kNotFound)
// naming a pigment the set does not hold, Error(kInvalidArgument) naming a fraction that is not finite.
std::vector<double> fractions_of(const fit::PigmentSet& pigments, const recipe::Recipe& recipe);
// The recipe with concentrations x (pigments at exactly 0 are not listed), other fields from `base`.
recipe::Recipe with_fractions(const fit::PigmentSet& pigments, const recipe::Recipe& base,
                              const std::vector<double>& x);

struct ColourJacobian {
  Eigen::Matrix<double, 3, Eigen::Dynamic> j;      // ∂(L*, a*, b*)/∂xᵢ
  Eigen::Matrix3d u;                               // left singular vectors
  Eigen::Vector3d singular_values;                 // σ₁ ≥ σ₂ ≥ σ₃ (zeros past n)
  Eigen::MatrixXd v;                               // n × n right singular vectors, V = [V_c V_t]
  Eigen::Matrix<double, Eigen::Dynamic, 3> v_lab;  // n × 3, V Σ⁻¹ Uᵀ over the kept singular values
  int rank = 0;
  double step = kFiniteDifferenceStep;
  // Whether ΔLab along axis (0 = L*, 1 = a*, 2 = b*) is reached to first order: J V_Lab e_axis = e_axis
  // to 1e-6.
  bool reachable(int axis) const;
};

ColourJacobian colour_jacobian(const recipe::RecipeColorModel& model, const std::vector<double>& x,
                               double thickness_mm);

// Δx = V_Lab ΔLab (§3.7.2).
Eigen::VectorXd colour_step(const ColourJacobian& jacobian, const color::Lab& delta_lab);

}  // namespace appfab::editor
