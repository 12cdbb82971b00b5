// The GGX microfacet BTDF (Walter et al. 2007), spec App. B Fig. B.2.
#include "appfab/lens/rough.h"

#include <cmath>
#include <numbers>

namespace appfab::lens {

double ggx_d(double cos_m, double alpha) {
  if (cos_m <= 0) return 0.0;
  const double c2 = cos_m * cos_m, tan2 = (1 - c2) / c2, a2 = alpha * alpha;
  const double s = a2 + tan2;
  return a2 / (std::numbers::pi * c2 * c2 * s * s);  // eq. 33
}

double ggx_g1(double cos_v, double v_dot_m, double alpha) {
  if (cos_v == 0 || v_dot_m / cos_v <= 0) return 0.0;  // χ⁺((v·m)/(v·n))
  const double c2 = cos_v * cos_v, tan2 = std::max(0.0, (1 - c2) / c2);
  return 2.0 / (1.0 + std::sqrt(1.0 + alpha * alpha * tan2));  // eq. 34
}

Vec3 sample_ggx_normal(const Vec3& n, double alpha, double u1, double u2) {
  const double theta = std::atan(alpha * std::sqrt(u1 / (1.0 - u1)));  // eq. 35
  const double phi = 2.0 * std::numbers::pi * u2;                      // eq. 36
  // An orthonormal frame around n (Duff et al. 2017, "Building an orthonormal basis, revisited").
  const double sign = std::copysign(1.0, n.z());
  const double a = -1.0 / (sign + n.z()), b = n.x() * n.y() * a;
  const Vec3 t1(1.0 + sign * n.x() * n.x() * a, sign * b, -sign * n.x());
  const Vec3 t2(b, sign + n.y() * n.y() * a, -n.y());
  const double st = std::sin(theta);
  return (st * std::cos(phi) * t1 + st * std::sin(phi) * t2 + std::cos(theta) * n).normalized();
}

bool rough_refract(const Vec3& d, const Vec3& n, double alpha, double eta_from, double eta_to, double u1,
                   double u2, bool fresnel, Vec3* t, double* weight) {
  *weight = 0;
  const Vec3 m = sample_ggx_normal(n, alpha, u1, u2);
  const double dm = d.dot(m), dn = d.dot(n);
  if (dm >= 0 || dn >= 0) return false;  // the eye sees the microfacet's back, or the surface's
  if (!refract(d, m, eta_from, eta_to, t)) return false;
  const double tn = t->dot(n), tm = t->dot(m);
  if (tn >= 0) return false;  // refracted back out of the macro-surface
  // G = G1(i, m)·G1(o, m) with i = −d (towards the eye) and o = t (into the glass), eq. 23 / 34.
  const double g = ggx_g1(-dn, -dm, alpha) * ggx_g1(tn, tm, alpha);
  double w = std::abs(dm) * g / (std::abs(dn) * std::abs(m.dot(n)));  // eq. 41
  if (fresnel) w *= fresnel_transmittance(-dm, eta_from, eta_to);
  *weight = w;
  return w > 0;
}

}  // namespace appfab::lens
