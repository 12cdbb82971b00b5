// Translucency variations of a recipe (spec §3.7.3): directions in pigment space that change the
// reflectance profile but not the colour.
//
// Contract
//   ⟨σ_t⟩ is the mean over bands of the mix's reduced extinction σ_t = Σ_p c_p σ_t,p (eq. 3.13), in
//   1/mm (mean_sigma_t_per_mm). It is affine in the pigment fractions x (the base takes 1 − Σx), so its
//   gradient g (mean_sigma_t_gradient: gᵢ = ⟨σ_t,i⟩ − ⟨σ_t,base⟩) is exact and constant.
//   translucency_basis(J, pigments, x): V_t = the columns of J's V past its rank (the null space N of
//   the colour Jacobian, n − rank directions). Spec: "the closest direction T in the space defined by
//   V_t" to C = x, the current concentrations (scaling x by s scales ⟨σ_t⟩ by about s): V_t T = C in
//   the least-squares sense. S and R are orthonormal directions of N with g·S = g·R = 0 (colour and
//   ⟨σ_t⟩ unchanged to first order), the first two of an orthonormal basis of N ∩ g⊥ taken from V_t
//   in column order, each signed so that its largest component is positive. T is then the part of
//   V_t's least-squares solution orthogonal to S and R, normalised: the unit vector along the
//   projection of g onto N, signed so that T·C ≥ 0; T, S, R are orthonormal and J T = 0.
//   Too few pigments (reported, not faked): with n pigments and a colour Jacobian of rank 3, N has
//   n − 3 directions: n ≥ 6 gives T, S and R; n = 5 gives T and S (R missing); n = 4 gives T only;
//   n ≤ 3 none. T is missing too when ⟨σ_t⟩ cannot change inside N (|P_N g| ≤ 1e-9 |g|: every
//   colour-neutral move keeps ⟨σ_t⟩), and then S, R span N. A missing direction is std::nullopt with
//   its reason in *_reason ("5 pigments leave 2 colour-neutral directions (T, S): R needs 6 pigments").
//   Errors: Error(kInvalidArgument) when x or J do not match the pigment set.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "appfab/editor/colour_variations.h"
#include "appfab/fit/pigments.h"

namespace appfab::editor {

// ⟨σ_t⟩ of the full concentration vector c (components order), 1/mm.
double mean_sigma_t_per_mm(const fit::PigmentSet& pigments, const std::vector<double>& c);
// ∂⟨σ_t⟩/∂xᵢ (1/mm per unit fraction), pigment_names() order.
Eigen::VectorXd mean_sigma_t_gradient(const fit::PigmentSet& pigments);

struct TranslucencyBasis {
  std::optional<Eigen::VectorXd> t, s, r;  // unit vectors in x
  std::string t_reason, s_reason, r_reason;
  Eigen::VectorXd gradient;  // g
  int null_dimension = 0;    // n − rank
};

TranslucencyBasis translucency_basis(const ColourJacobian& jacobian, const fit::PigmentSet& pigments,
                                     const std::vector<double>& x);

}  // namespace appfab::editor
