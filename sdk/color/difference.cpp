#include "appfab/color/difference.h"

#include <cmath>

#include "appfab/core/error.h"

namespace appfab::color {

double delta_e_ab(const Lab& p, const Lab& q) {
  const double dL = p.L - q.L, da = p.a - q.a, db = p.b - q.b;
  return std::sqrt(dL * dL + da * da + db * db);
}

// Sharma, Wu & Dalal (2005), their step-by-step implementation notes.
double ciede2000(const Lab& p, const Lab& q, double kL, double kC, double kH) {
  require(kL > 0 && std::isfinite(kL), "kL", kL, "must be finite and > 0");
  require(kC > 0 && std::isfinite(kC), "kC", kC, "must be finite and > 0");
  require(kH > 0 && std::isfinite(kH), "kH", kH, "must be finite and > 0");
  constexpr double kDeg = M_PI / 180.0;
  constexpr double k25pow7 = 6103515625.0;  // 25^7
  const double C1ab = std::hypot(p.a, p.b), C2ab = std::hypot(q.a, q.b);
  const double Cbar = 0.5 * (C1ab + C2ab);
  const double Cbar7 = std::pow(Cbar, 7);
  const double G = 0.5 * (1.0 - std::sqrt(Cbar7 / (Cbar7 + k25pow7)));
  const double a1 = (1.0 + G) * p.a, a2 = (1.0 + G) * q.a;
  const double C1 = std::hypot(a1, p.b), C2 = std::hypot(a2, q.b);
  auto hue = [&](double b, double a) {  // h' = 0 when a' = b = 0
    if (a == 0.0 && b == 0.0) return 0.0;
    double h = std::atan2(b, a) / kDeg;
    if (h < 0) h += 360.0;
    return h;
  };
  const double h1 = hue(p.b, a1), h2 = hue(q.b, a2);
  const double dL = q.L - p.L;
  const double dC = C2 - C1;
  double dh = 0.0;
  const double C1C2 = C1 * C2;
  if (C1C2 != 0.0) {
    dh = h2 - h1;
    if (dh > 180.0)
      dh -= 360.0;
    else if (dh < -180.0)
      dh += 360.0;
  }
  const double dH = 2.0 * std::sqrt(C1C2) * std::sin(0.5 * dh * kDeg);
  const double Lbar = 0.5 * (p.L + q.L);
  const double Cbarp = 0.5 * (C1 + C2);
  double hbar = h1 + h2;
  if (C1C2 != 0.0) {
    if (std::abs(h1 - h2) <= 180.0)
      hbar *= 0.5;
    else if (h1 + h2 < 360.0)
      hbar = 0.5 * (h1 + h2 + 360.0);
    else
      hbar = 0.5 * (h1 + h2 - 360.0);
  }
  const double T = 1.0 - 0.17 * std::cos((hbar - 30.0) * kDeg) + 0.24 * std::cos(2.0 * hbar * kDeg) +
                   0.32 * std::cos((3.0 * hbar + 6.0) * kDeg) - 0.20 * std::cos((4.0 * hbar - 63.0) * kDeg);
  const double dtheta = 30.0 * std::exp(-std::pow((hbar - 275.0) / 25.0, 2));
  const double Cbarp7 = std::pow(Cbarp, 7);
  const double RC = 2.0 * std::sqrt(Cbarp7 / (Cbarp7 + k25pow7));
  const double L50 = (Lbar - 50.0) * (Lbar - 50.0);
  const double SL = 1.0 + 0.015 * L50 / std::sqrt(20.0 + L50);
  const double SC = 1.0 + 0.045 * Cbarp;
  const double SH = 1.0 + 0.015 * Cbarp * T;
  const double RT = -std::sin(2.0 * dtheta * kDeg) * RC;
  const double tL = dL / (kL * SL), tC = dC / (kC * SC), tH = dH / (kH * SH);
  return std::sqrt(tL * tL + tC * tC + tH * tH + RT * tC * tH);
}

MetamerismReport metamerism_index(const std::vector<double>& r1, const std::vector<double>& r2,
                                  const TristimulusWeights& reference, const TristimulusWeights& test) {
  if (reference.wavelengths_nm != test.wavelengths_nm)
    throw Error(ErrorCode::kInvalidArgument,
                "metamerism_index: the reference and test weights use different grids");
  const Xyz a_ref = reference.xyz(r1), b_ref = reference.xyz(r2);
  const Xyz a_test = test.xyz(r1), b_test = test.xyz(r2);
  MetamerismReport m;
  m.delta_e00_reference = ciede2000(xyz_to_lab(a_ref, reference.white), xyz_to_lab(b_ref, reference.white));
  const Lab la = xyz_to_lab(a_test, test.white);
  m.delta_e00_test = ciede2000(la, xyz_to_lab(b_test, test.white));
  auto ratio = [](double x, double y) { return y > 0 ? x / y : 1.0; };
  // Multiplicative correction of the second sample for the mismatch under the reference.
  const Xyz b_corr{b_test.X * ratio(a_ref.X, b_ref.X), b_test.Y * ratio(a_ref.Y, b_ref.Y),
                   b_test.Z * ratio(a_ref.Z, b_ref.Z)};
  m.index = ciede2000(la, xyz_to_lab(b_corr, test.white));
  return m;
}

}  // namespace appfab::color
