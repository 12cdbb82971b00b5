#include "appfab/color/colorimetry.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "appfab/color/cie.h"
#include "appfab/core/error.h"

namespace appfab::color {

namespace {
// CIE 15:2004 CIELAB with the exact rational constants (ε = (6/29)³, κ = (29/3)³).
constexpr double kEpsilon = 216.0 / 24389.0;
constexpr double kKappa = 24389.0 / 27.0;
double f_lab(double t) { return t > kEpsilon ? std::cbrt(t) : (kKappa * t + 16.0) / 116.0; }
double f_lab_inverse(double f) {
  const double f3 = f * f * f;
  return f3 > kEpsilon ? f3 : (116.0 * f - 16.0) / kKappa;
}
std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
void check_white(const Xyz& w) {
  if (!(w.X > 0 && w.Y > 0 && w.Z > 0) || !std::isfinite(w.X + w.Y + w.Z))
    throw Error(ErrorCode::kInvalidArgument, "white = (" + num(w.X) + ", " + num(w.Y) + ", " + num(w.Z) +
                                                 "): components must be finite and > 0");
}
}  // namespace

Xyy to_xyy(const Xyz& c) {
  const double s = c.X + c.Y + c.Z;
  if (!(s > 0) || !std::isfinite(s))
    throw Error(ErrorCode::kInvalidArgument, "xyz = (" + num(c.X) + ", " + num(c.Y) + ", " + num(c.Z) +
                                                 "): chromaticity undefined (X + Y + Z must be > 0)");
  return {c.X / s, c.Y / s, c.Y};
}

Xyz to_xyz(const Xyy& c) {
  if (!(c.y > 0) || !std::isfinite(c.x + c.Y))
    throw Error(ErrorCode::kInvalidArgument,
                "xyY = (" + num(c.x) + ", " + num(c.y) + ", " + num(c.Y) + "): y must be > 0 and all finite");
  return {c.x * c.Y / c.y, c.Y, (1.0 - c.x - c.y) * c.Y / c.y};
}

Lab xyz_to_lab(const Xyz& xyz, const Xyz& white) {
  check_white(white);
  const double fx = f_lab(xyz.X / white.X), fy = f_lab(xyz.Y / white.Y), fz = f_lab(xyz.Z / white.Z);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

Xyz lab_to_xyz(const Lab& lab, const Xyz& white) {
  check_white(white);
  const double fy = (lab.L + 16.0) / 116.0, fx = fy + lab.a / 500.0, fz = fy - lab.b / 200.0;
  // Y from L directly where L <= κε (= 8), as CIE 15 does, so the linear branch inverts exactly.
  const double yr = lab.L > kKappa * kEpsilon ? fy * fy * fy : lab.L / kKappa;
  return {white.X * f_lab_inverse(fx), white.Y * yr, white.Z * f_lab_inverse(fz)};
}

double chroma(const Lab& lab) { return std::hypot(lab.a, lab.b); }

double hue_deg(const Lab& lab) {
  double h = std::atan2(lab.b, lab.a) * 180.0 / M_PI;
  if (h < 0) h += 360.0;
  return h;
}

Xyz TristimulusWeights::xyz(const double* r) const {
  Xyz c;
  for (std::size_t i = 0; i < wx.size(); ++i) {
    c.X += wx[i] * r[i];
    c.Y += wy[i] * r[i];
    c.Z += wz[i] * r[i];
  }
  return c;
}

Xyz TristimulusWeights::xyz(const std::vector<double>& r) const {
  if (r.size() != wx.size())
    throw Error(ErrorCode::kInvalidArgument, "reflectance: " + std::to_string(r.size()) +
                                                 " samples, the grid has " + std::to_string(wx.size()));
  return xyz(r.data());
}

namespace {
// Σ S ȳ over the CMF grid (the normalisation k = 100 / this, CIE 15:2004).
std::vector<double> illuminant_on_cmf_grid(const Spectrum& illuminant) {
  validate_spectrum(illuminant, "illuminant", SpectrumRules{50.0, true, 2});
  return illuminant.sample(cie1931_2deg().wavelengths_nm);
}
double normalisation(const std::vector<double>& s) {
  const auto& cmf = cie1931_2deg();
  double sum = 0;
  for (std::size_t i = 0; i < s.size(); ++i) sum += s[i] * cmf.y[i];
  if (!(sum > 0)) throw Error(ErrorCode::kInvalidArgument, "illuminant: no power where ȳ > 0 (Σ S ȳ = 0)");
  return 100.0 / sum;
}
}  // namespace

Xyz white_point(const Spectrum& illuminant) {
  return reflectance_xyz(Spectrum{{360.0, 830.0}, {1.0, 1.0}}, illuminant);
}

Xyz reflectance_xyz(const Spectrum& reflectance, const Spectrum& illuminant) {
  validate_spectrum(reflectance, "reflectance", SpectrumRules{1e9, false, 1});
  const auto& cmf = cie1931_2deg();
  const std::vector<double> s = illuminant_on_cmf_grid(illuminant);
  const double k = normalisation(s);
  Xyz c;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double sr = s[i] * reflectance.at(cmf.wavelengths_nm[i]);
    c.X += sr * cmf.x[i];
    c.Y += sr * cmf.y[i];
    c.Z += sr * cmf.z[i];
  }
  return {k * c.X, k * c.Y, k * c.Z};
}

TristimulusWeights tristimulus_weights(const Spectrum& illuminant, const std::vector<double>& grid_nm) {
  validate_spectrum(Spectrum{grid_nm, std::vector<double>(grid_nm.size(), 0.0)}, "reflectance grid",
                    SpectrumRules{1e9, false, 1});
  const auto& cmf = cie1931_2deg();
  const std::vector<double> s = illuminant_on_cmf_grid(illuminant);
  const double k = normalisation(s);
  TristimulusWeights w;
  w.wavelengths_nm = grid_nm;
  const std::size_t n = grid_nm.size();
  w.wx.assign(n, 0.0);
  w.wy.assign(n, 0.0);
  w.wz.assign(n, 0.0);
  // r(λ) = Σ_j r_j φ_j(λ) with hat functions φ_j (linear interpolation; the end samples held
  // outside the grid): W_j = k Σ_λ S(λ) x̄(λ) φ_j(λ).
  auto add = [&](std::size_t j, double phi, std::size_t i) {
    const double sk = k * s[i] * phi;
    w.wx[j] += sk * cmf.x[i];
    w.wy[j] += sk * cmf.y[i];
    w.wz[j] += sk * cmf.z[i];
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double lambda = cmf.wavelengths_nm[i];
    if (lambda <= grid_nm.front()) {
      add(0, 1.0, i);
    } else if (lambda >= grid_nm.back()) {
      add(n - 1, 1.0, i);
    } else {
      const std::size_t j =
          std::size_t(std::upper_bound(grid_nm.begin(), grid_nm.end(), lambda) - grid_nm.begin()) - 1;
      const double t = (lambda - grid_nm[j]) / (grid_nm[j + 1] - grid_nm[j]);
      add(j, 1.0 - t, i);
      add(j + 1, t, i);
    }
  }
  w.white = w.xyz(std::vector<double>(n, 1.0));
  return w;
}

}  // namespace appfab::color
