// Chromatic adaptation: the Bradford transform (Lam 1985; CIE 159:2004 uses its linearised form),
// a von Kries scaling in the Bradford cone space.
//
// Contract
//   bradford_matrix(src, dst) is the 3 × 3 M⁻¹ diag(ρ_d/ρ_s, γ_d/γ_s, β_d/β_s) M with the
//   Bradford M = [0.8951 0.2664 −0.1614; −0.7502 1.7135 0.0367; 0.0389 −0.0685 1.0296];
//   bradford_adapt(xyz, src, dst) applies it: a colour seen under white `src` to the corresponding
//   colour under `dst` (src itself maps to dst exactly). Whites must have Y > 0 and positive cone
//   responses; otherwise Error(kInvalidArgument) naming the white.
//   inverse(m) is the exact inverse of a 3 × 3 matrix by its adjugate (the colour matrices here are
//   well conditioned; a singular m gives non-finite entries).
#pragma once

#include <array>

#include "appfab/color/colorimetry.h"

namespace appfab::color {

using Matrix3 = std::array<std::array<double, 3>, 3>;

Matrix3 bradford_matrix(const Xyz& source_white, const Xyz& destination_white);
Xyz bradford_adapt(const Xyz& xyz, const Xyz& source_white, const Xyz& destination_white);
Xyz apply(const Matrix3& m, const Xyz& xyz);
Matrix3 inverse(const Matrix3& m);

}  // namespace appfab::color
