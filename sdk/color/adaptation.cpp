#include "appfab/color/adaptation.h"

#include <cmath>
#include <sstream>

#include "appfab/core/error.h"

namespace appfab::color {

namespace {
// Bradford cone-response matrix (Lam 1985; Lindbloom, "Chromatic Adaptation").
constexpr Matrix3 kM{{{0.8951, 0.2664, -0.1614}, {-0.7502, 1.7135, 0.0367}, {0.0389, -0.0685, 1.0296}}};

Matrix3 multiply(const Matrix3& x, const Matrix3& y) {
  Matrix3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += x[i][k] * y[k][j];
  return r;
}
std::array<double, 3> cone(const Xyz& w, const char* which) {
  const Xyz c = apply(kM, w);
  if (!(w.Y > 0) || !(c.X > 0 && c.Y > 0 && c.Z > 0) || !std::isfinite(c.X + c.Y + c.Z)) {
    std::ostringstream o;
    o << which << " = (" << w.X << ", " << w.Y << ", " << w.Z
      << "): not a white (Y and cone responses must be > 0)";
    throw Error(ErrorCode::kInvalidArgument, o.str());
  }
  return {c.X, c.Y, c.Z};
}
}  // namespace

Matrix3 inverse(const Matrix3& m) {
  const double a = m[0][0], b = m[0][1], c = m[0][2], d = m[1][0], e = m[1][1], f = m[1][2], g = m[2][0],
               h = m[2][1], i = m[2][2];
  const double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
  const double det = a * A + b * B + c * C;
  return {{{A / det, -(b * i - c * h) / det, (b * f - c * e) / det},
           {B / det, (a * i - c * g) / det, -(a * f - c * d) / det},
           {C / det, -(a * h - b * g) / det, (a * e - b * d) / det}}};
}

Xyz apply(const Matrix3& m, const Xyz& v) {
  return {m[0][0] * v.X + m[0][1] * v.Y + m[0][2] * v.Z, m[1][0] * v.X + m[1][1] * v.Y + m[1][2] * v.Z,
          m[2][0] * v.X + m[2][1] * v.Y + m[2][2] * v.Z};
}

Matrix3 bradford_matrix(const Xyz& source_white, const Xyz& destination_white) {
  const auto s = cone(source_white, "source_white"), d = cone(destination_white, "destination_white");
  Matrix3 scale{};
  for (int i = 0; i < 3; ++i) scale[i][i] = d[i] / s[i];
  static const Matrix3 kMinv = inverse(kM);
  return multiply(kMinv, multiply(scale, kM));
}

Xyz bradford_adapt(const Xyz& xyz, const Xyz& source_white, const Xyz& destination_white) {
  return apply(bradford_matrix(source_white, destination_white), xyz);
}

}  // namespace appfab::color
