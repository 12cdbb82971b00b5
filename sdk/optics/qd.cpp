#include "appfab/optics/qd.h"

#include <cmath>
#include <cstddef>
#include <vector>

namespace appfab::optics {
namespace detail {

const BoundaryConstants& boundary_constants(double eta) {
  thread_local BoundaryConstants cached;
  if (cached.eta != eta) {
    const double c1x2 = fresnel_moment_2c1(eta), c2x3 = fresnel_moment_3c2(eta);
    cached.a = (1 + c2x3) / (1 - c1x2);  // Habel et al. 2013 §4.1
    cached.c_phi = (1 - c1x2) / 4;       // Habel et al. 2013 Table 2
    cached.c_e = (1 - c2x3) / 2;
    cached.eta = eta;
  }
  return cached;
}

void validate_qd_arguments(double albedo, double sigma_t_per_mm, double eta, double thickness_mm) {
  require(std::isfinite(albedo) && albedo > 0 && albedo < 1, "albedo", albedo, "must be in (0, 1)");
  require(std::isfinite(sigma_t_per_mm) && sigma_t_per_mm > 0, "sigma_t_per_mm", sigma_t_per_mm,
          "must be finite and > 0");
  require(std::isfinite(eta) && eta > 1.0 / 3 && eta <= 3, "eta", eta, "must be in (1/3, 3]");
  require(!std::isnan(thickness_mm) && thickness_mm > 0, "thickness_mm", thickness_mm,
          "must be > 0 (or +inf for a semi-infinite medium)");
}

namespace {

// sum_i a[i] g[i] with four partial sums (the compiler may not reorder a plain double sum).
double dot(const double* a, const double* g, std::size_t n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i] * g[i];
    s1 += a[i + 1] * g[i + 1];
    s2 += a[i + 2] * g[i + 2];
    s3 += a[i + 3] * g[i + 3];
  }
  for (; i < n; ++i) s0 += a[i] * g[i];
  return (s0 + s1) + (s2 + s3);
}

}  // namespace

void sum_gaussians(std::span<const double> amp, std::span<const double> b, int n_deriv, const double* dA,
                   const double* dB, std::span<const double> r_mm, double* out_value, double* out_deriv) {
  const std::size_t n = amp.size(), m = r_mm.size();
  for (double r : r_mm) require(std::isfinite(r) && r >= 0, "r_mm", r, "must be finite and >= 0");
  std::vector<double> g(n), q(n), rho(n);
  constexpr double kUnderflow = -708;  // e^{-708}: smallest normal double
  constexpr double kTiny = 1e-300;     // flushed to 0 (avoids denormal arithmetic)
  std::size_t j = 0;
  while (j < m) {
    // A run r_j, r_j + h, r_j + 2h, ... of at least 3 equally spaced ascending radii (to 1e-13
    // relative: the recurrence then evaluates e^{b r^2} at r within 1e-13 r of the given one, a
    // relative change of at most 2 |b| r^2 1e-13 <= 1.4e-10 for the terms above the underflow).
    const double r0 = r_mm[j];
    double h = 0;
    std::size_t e = j + 1;
    if (j + 2 < m && r_mm[j + 1] > r0) {
      h = r_mm[j + 1] - r0;
      while (e < m && e - j < std::size_t(kQdRunLength) &&
             std::abs(r_mm[e] - (r0 + double(e - j) * h)) <= 1e-13 * r_mm[e])
        ++e;
    }
    if (e - j < 3) e = j + 1;
    const std::size_t len = e - j;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = b[i] * r0 * r0;
      g[i] = t < kUnderflow ? 0.0 : std::exp(t);
    }
    if (len > 1) {
      // g(r + h) = g(r) q(r), q(r) = e^{b (2 r h + h^2)}, q(r + h) = q(r) e^{2 b h^2}: exact in real
      // arithmetic; in double the relative rounding after s steps is <= (s^2/2 + 2s) ulp (< 1e-12 for
      // s < kQdRunLength).
      for (std::size_t i = 0; i < n; ++i) {
        if (g[i] == 0) {
          q[i] = rho[i] = 0;
        } else {
          const double tq = b[i] * h * (2 * r0 + h), tr = 2 * b[i] * h * h;
          q[i] = tq < kUnderflow ? 0.0 : std::exp(tq);
          rho[i] = tr < kUnderflow ? 0.0 : std::exp(tr);
        }
      }
    }
    for (std::size_t s = 0; s < len; ++s) {
      const std::size_t at = j + s;
      const double r2 = r_mm[at] * r_mm[at];
      out_value[at] = dot(amp.data(), g.data(), n);
      for (int k = 0; k < n_deriv; ++k)
        out_deriv[std::size_t(k) * m + at] =
            dot(dA + std::size_t(k) * n, g.data(), n) + r2 * dot(dB + std::size_t(k) * n, g.data(), n);
      if (s + 1 == len) break;
      for (std::size_t i = 0; i < n; ++i) {
        const double gn = g[i] * q[i];
        const bool tiny = gn < kTiny;
        g[i] = tiny ? 0.0 : gn;
        q[i] = tiny ? 0.0 : q[i] * rho[i];
      }
    }
    j = e;
  }
}

}  // namespace detail

std::vector<double> qd_profile(double albedo, double sigma_t_per_mm, double eta, double thickness_mm,
                               std::span<const double> r_mm) {
  const QdGaussians<double> g = qd_gaussians(albedo, sigma_t_per_mm, eta, thickness_mm);
  std::vector<double> out(r_mm.size());
  g.profile(r_mm, out.data());
  return out;
}

}  // namespace appfab::optics
