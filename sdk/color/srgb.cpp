#include "appfab/color/srgb.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "appfab/core/error.h"

#include "appfab/color/adaptation.h"

namespace appfab::color {

namespace {
// IEC 61966-2-1:1999 (linear RGB → XYZ, white D65).
constexpr Matrix3 kRgbToXyz{{{0.4124, 0.3576, 0.1805}, {0.2126, 0.7152, 0.0722}, {0.0193, 0.1192, 0.9505}}};
const Matrix3& xyz_to_rgb_matrix() {
  static const Matrix3 m = inverse(kRgbToXyz);
  return m;
}
}  // namespace

// IEC 61966-2-1: 12.92 C below 0.0031308, 1.055 C^(1/2.4) − 0.055 above; odd extension.
double srgb_encode(double c) {
  const double a = std::abs(c);
  const double e = a <= 0.0031308 ? 12.92 * a : 1.055 * std::pow(a, 1.0 / 2.4) - 0.055;
  return std::copysign(e, c);
}

double srgb_decode(double v) {
  const double a = std::abs(v);
  const double c = a <= 0.04045 ? a / 12.92 : std::pow((a + 0.055) / 1.055, 2.4);
  return std::copysign(c, v);
}

Rgb xyz_to_linear_srgb(const Xyz& xyz) {
  const Xyz v = apply(xyz_to_rgb_matrix(), Xyz{xyz.X / 100.0, xyz.Y / 100.0, xyz.Z / 100.0});
  return {v.X, v.Y, v.Z};
}

Xyz linear_srgb_to_xyz(const Rgb& c) {
  const Xyz v = apply(kRgbToXyz, Xyz{c.r, c.g, c.b});
  return {100.0 * v.X, 100.0 * v.Y, 100.0 * v.Z};
}

SrgbColour xyz_to_srgb(const Xyz& xyz) {
  if (!std::isfinite(xyz.X + xyz.Y + xyz.Z)) {
    std::ostringstream o;
    o << "xyz = (" << xyz.X << ", " << xyz.Y << ", " << xyz.Z << "): not finite";
    throw Error(ErrorCode::kInvalidArgument, o.str());
  }
  SrgbColour out;
  out.linear = xyz_to_linear_srgb(xyz);
  const double ch[3] = {out.linear.r, out.linear.g, out.linear.b};
  double enc[3];
  for (int i = 0; i < 3; ++i) {
    const double excess = std::max({0.0, -ch[i], ch[i] - 1.0});
    out.excess = std::max(out.excess, excess);
    enc[i] = srgb_encode(std::clamp(ch[i], 0.0, 1.0));
    out.rgb8[i] = static_cast<std::uint8_t>(std::lround(enc[i] * 255.0));
  }
  out.clipped = out.excess > 1e-9;
  out.encoded = {enc[0], enc[1], enc[2]};
  return out;
}

SrgbColour xyz_to_srgb(const Xyz& xyz, const Xyz& white) {
  return xyz_to_srgb(bradford_adapt(xyz, white, kSrgbWhite));
}

Xyz srgb_to_xyz(const Rgb& e) {
  return linear_srgb_to_xyz({srgb_decode(e.r), srgb_decode(e.g), srgb_decode(e.b)});
}

}  // namespace appfab::color
