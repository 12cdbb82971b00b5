#include "appfab/lens/optics.h"

#include <cmath>

namespace appfab::lens {

bool refract(const Vec3& d, const Vec3& n, double eta_from, double eta_to, Vec3* t) {
  const double cos_i = -n.dot(d);
  if (cos_i <= 0) return false;
  const double eta = eta_from / eta_to;
  const double sin2_t = eta * eta * (1.0 - cos_i * cos_i);
  if (sin2_t >= 1.0) return false;  // total internal reflection
  const double cos_t = std::sqrt(1.0 - sin2_t);
  *t = (eta * d + (eta * cos_i - cos_t) * n).normalized();  // Snell's law, vector form
  return true;
}

double fresnel_transmittance(double cos_i, double eta_from, double eta_to) {
  const double eta = eta_from / eta_to;
  const double sin2_t = eta * eta * (1.0 - cos_i * cos_i);
  if (sin2_t >= 1.0) return 0.0;
  const double cos_t = std::sqrt(1.0 - sin2_t);
  // Fresnel equations for the amplitude ratios (Hecht, Optics, §4.6).
  const double rs = (eta_from * cos_i - eta_to * cos_t) / (eta_from * cos_i + eta_to * cos_t);
  const double rp = (eta_from * cos_t - eta_to * cos_i) / (eta_from * cos_t + eta_to * cos_i);
  return 1.0 - 0.5 * (rs * rs + rp * rp);
}

bool slab_direction(double depth_mm, double gap_mm, double ior, double dx_mm, double dy_mm, Vec3* t) {
  const double dist = std::hypot(dx_mm, dy_mm);
  if (depth_mm <= 0) return false;
  if (dist == 0) {
    *t = Vec3(0, 0, -1);
    return true;
  }
  double sin_g;
  if (gap_mm <= 0) {
    sin_g = dist / std::hypot(dist, depth_mm);
  } else {
    // Horizontal travel f(θ) = depth·tan θ + gap·tan(asin(η sin θ)) grows monotonically from 0 to ∞
    // on [0, θ_c), θ_c = asin(1/η): bisection on sin θ.
    double lo = 0, hi = 1.0 / ior;
    for (int it = 0; it < 60; ++it) {
      const double s = 0.5 * (lo + hi);
      const double sa = ior * s;
      const double f = depth_mm * s / std::sqrt(1 - s * s) + gap_mm * sa / std::sqrt(1 - sa * sa);
      (f < dist ? lo : hi) = s;
    }
    sin_g = 0.5 * (lo + hi);
    if (ior * sin_g >= 1.0 - 1e-12) return false;
  }
  const double cos_g = std::sqrt(1 - sin_g * sin_g);
  *t = Vec3(sin_g * dx_mm / dist, sin_g * dy_mm / dist, -cos_g);
  return true;
}

bool facet_normal(const Vec3& eye, const Vec3& p, double qx_mm, double qy_mm, const LensSetup& setup,
                  Vec3* n) {
  const Vec3 i = (p - eye).normalized();
  Vec3 t;
  if (!slab_direction(p.z(), setup.source_gap_mm, setup.ior, qx_mm - p.x(), qy_mm - p.y(), &t)) return false;
  // Snell's law η_i·(i × n) = η_t·(t × n) makes η_i·i − η_t·t parallel to n (the generalised
  // half-vector of refraction, Walter et al. 2007 eq. 16); eq. 4.2 is its in-plane angle form.
  if (i.dot(t) <= 1.0 / setup.ior + 1e-9) return false;  // would need n·i ≥ 0
  Vec3 h = i - setup.ior * t;
  if (h.z() <= 0) return false;
  *n = h.normalized();
  return true;
}

bool trace_to_source(const Vec3& eye, const Vec3& p, const Vec3& n, const LensSetup& setup, bool fresnel,
                     double* qx_mm, double* qy_mm, double* transmittance) {
  const Vec3 d = (p - eye).normalized();
  Vec3 t;
  if (!refract(d, n, 1.0, setup.ior, &t)) return false;
  if (!glass_to_source(p, t, setup, fresnel, qx_mm, qy_mm, transmittance)) return false;
  if (fresnel) *transmittance *= fresnel_transmittance(-n.dot(d), 1.0, setup.ior);
  return true;
}

bool glass_to_source(const Vec3& p, const Vec3& t, const LensSetup& setup, bool fresnel, double* qx_mm,
                     double* qy_mm, double* transmittance) {
  if (t.z() >= 0) return false;
  const double s = p.z() / -t.z();
  const Vec3 x = p + s * t;  // on the bottom plane z = 0
  if (x.x() < 0 || x.x() > setup.lens_mm || x.y() < 0 || x.y() > setup.lens_mm) return false;
  Vec3 a;
  const Vec3 up(0, 0, 1);
  if (!refract(t, up, setup.ior, 1.0, &a)) return false;
  const double s2 = setup.source_gap_mm / -a.z();
  *qx_mm = x.x() + s2 * a.x();
  *qy_mm = x.y() + s2 * a.y();
  *transmittance = fresnel ? fresnel_transmittance(-t.z(), setup.ior, 1.0) : 1.0;
  return true;
}

Vec3 eye_position(const LensSetup& setup) {
  return Vec3(0.5 * setup.lens_mm + setup.eye_dx_mm, 0.5 * setup.lens_mm + setup.eye_dy_mm, setup.eye_mm);
}

}  // namespace appfab::lens
