#include "appfab/optics/qd.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include "gauss_legendre.h"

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
  // Past these the Gaussians' variances over- or underflow (NaN measured from 1e200 and 1e-300 /mm).
  require(sigma_t_per_mm >= kQdMinSigmaTPerMm && sigma_t_per_mm <= kQdMaxSigmaTPerMm, "sigma_t_per_mm",
          sigma_t_per_mm, "must be in [1e-9, 1e9] /mm (mean free paths of 1 pm to 1000 km)");
  require(std::isfinite(eta) && eta > 1.0 / 3 && eta <= 3, "eta", eta, "must be in (1/3, 3]");
  require(!std::isnan(thickness_mm) && thickness_mm > 0, "thickness_mm", thickness_mm,
          "must be > 0 (or +inf for a semi-infinite medium)");
}

namespace {

constexpr double kUnderflow = -708;  // e^{-708}: smallest normal double
constexpr double kTiny = 1e-300;     // flushed to 0 (avoids denormal arithmetic)

// One radius of a run: sums[0] = sum_i amp_i g_i, sums[1 + k] = sum_i dA[k][i] g_i,
// sums[1 + N + k] = sum_i dB[k][i] g_i over i in [i0, n), then (if `step`) g_i <- g_i q_i,
// q_i <- q_i rho_i, all in one pass. Two interleaved partial sums per quantity (a plain double sum
// is not reordered by the compiler). N < 0: the run-time count nd, for Jets larger than 4.
template <int N>
void run_step(std::size_t i0, std::size_t n, int nd, const double* amp, const double* dA, const double* dB,
              double* g, double* q, const double* rho, bool step, double* sums) {
  const int nk = N >= 0 ? N : nd;
  if constexpr (N >= 0) {
    constexpr int kMax = 1 + 2 * N;
    double acc0[kMax] = {}, acc1[kMax] = {};
    std::size_t i = i0;
    for (; i + 2 <= n; i += 2) {
      const double g0 = g[i], g1 = g[i + 1];
      acc0[0] += amp[i] * g0;
      acc1[0] += amp[i + 1] * g1;
      for (int k = 0; k < N; ++k) {
        acc0[1 + k] += dA[std::size_t(k) * n + i] * g0;
        acc1[1 + k] += dA[std::size_t(k) * n + i + 1] * g1;
        acc0[1 + N + k] += dB[std::size_t(k) * n + i] * g0;
        acc1[1 + N + k] += dB[std::size_t(k) * n + i + 1] * g1;
      }
    }
    for (; i < n; ++i) {
      acc0[0] += amp[i] * g[i];
      for (int k = 0; k < N; ++k) {
        acc0[1 + k] += dA[std::size_t(k) * n + i] * g[i];
        acc0[1 + N + k] += dB[std::size_t(k) * n + i] * g[i];
      }
    }
    for (int k = 0; k < kMax; ++k) sums[k] = acc0[k] + acc1[k];
  } else {
    for (int k = 0; k < 1 + 2 * nk; ++k) sums[k] = 0;
    for (std::size_t i = i0; i < n; ++i) {
      sums[0] += amp[i] * g[i];
      for (int k = 0; k < nk; ++k) {
        sums[1 + k] += dA[std::size_t(k) * n + i] * g[i];
        sums[1 + nk + k] += dB[std::size_t(k) * n + i] * g[i];
      }
    }
  }
  if (!step) return;
  for (std::size_t i = i0; i < n; ++i) {
    const double gn = g[i] * q[i];
    const bool tiny = gn < kTiny;
    g[i] = tiny ? 0.0 : gn;
    q[i] = tiny ? 0.0 : q[i] * rho[i];
  }
}

template <int N>
void sum_runs(std::span<const double> amp, std::span<const double> b, int nd, const double* dA,
              const double* dB, std::span<const double> r_mm, double* out_value, double* out_deriv) {
  const std::size_t n = amp.size(), m = r_mm.size();
  const int nk = N >= 0 ? N : nd;
  std::vector<double> g(n), q(n), rho(n), sums(1 + 2 * std::size_t(nk));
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
    // The variances increase with i, so the Gaussians that underflow at r0 (and stay 0 on the
    // ascending run) are a leading block [0, i0).
    std::size_t i0 = 0;
    while (i0 < n && b[i0] * r0 * r0 < kUnderflow) g[i0++] = 0;
    for (std::size_t i = i0; i < n; ++i) {
      const double t = b[i] * r0 * r0;
      g[i] = t < kUnderflow ? 0.0 : std::exp(t);
    }
    if (len > 1) {
      // g(r + h) = g(r) q(r), q(r) = e^{b (2 r h + h^2)}, q(r + h) = q(r) e^{2 b h^2}: exact in real
      // arithmetic; in double the relative rounding after s steps is <= (s^2/2 + 2s) ulp (< 1e-12 for
      // s < kQdRunLength).
      for (std::size_t i = i0; i < n; ++i) {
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
      run_step<N>(i0, n, nd, amp.data(), dA, dB, g.data(), q.data(), rho.data(), s + 1 < len, sums.data());
      const double r2 = r_mm[at] * r_mm[at];
      out_value[at] = sums[0];
      for (int k = 0; k < nk; ++k) out_deriv[std::size_t(k) * m + at] = sums[1 + k] + r2 * sums[1 + nk + k];
    }
    j = e;
  }
}

}  // namespace

void sum_gaussians(std::span<const double> amp, std::span<const double> b, int n_deriv, const double* dA,
                   const double* dB, std::span<const double> r_mm, double* out_value, double* out_deriv) {
  for (double r : r_mm) require(std::isfinite(r) && r >= 0, "r_mm", r, "must be finite and >= 0");
  switch (n_deriv) {
    case 0: return sum_runs<0>(amp, b, 0, dA, dB, r_mm, out_value, out_deriv);
    case 1: return sum_runs<1>(amp, b, 1, dA, dB, r_mm, out_value, out_deriv);
    case 2: return sum_runs<2>(amp, b, 2, dA, dB, r_mm, out_value, out_deriv);
    case 3: return sum_runs<3>(amp, b, 3, dA, dB, r_mm, out_value, out_deriv);
    case 4: return sum_runs<4>(amp, b, 4, dA, dB, r_mm, out_value, out_deriv);
    default: return sum_runs<-1>(amp, b, n_deriv, dA, dB, r_mm, out_value, out_deriv);
  }
}

DiskQuadrature disk_quadrature(std::span<const double> r_mm, double radius_mm) {
  require(std::isfinite(radius_mm) && radius_mm > 0, "source_radius_mm", radius_mm, "must be finite and > 0");
  for (double r : r_mm) require(std::isfinite(r) && r >= 0, "r_mm", r, "must be finite and >= 0");
  static const GaussLegendre gl = gauss_legendre(kQdDiskNodes);
  const double a = radius_mm, pi = std::numbers::pi;
  DiskQuadrature q;
  const std::size_t reserve = r_mm.size() * 2 * std::size_t(kQdDiskNodes);
  q.t.reserve(reserve);
  q.weight.reserve(reserve);
  q.owner.reserve(reserve);
  // Half angle of the arc of radius t about p (|p| = r) that lies inside the disk.
  auto theta = [a](double r, double t) {
    return std::acos(std::clamp((r * r + t * t - a * a) / (2 * r * t), -1.0, 1.0));
  };
  // Outside the disk (r > a): t = r + a cos(phi), node-major so equally spaced r give runs.
  for (int n = 0; n < kQdDiskNodes; ++n) {
    const double phi = pi * gl.x[n], dphi = pi * gl.w[n];
    for (std::size_t j = 0; j < r_mm.size(); ++j) {
      const double r = r_mm[j];
      if (r <= a) continue;
      const double t = r + a * std::cos(phi);
      q.t.push_back(t);
      q.weight.push_back(2 * t * theta(r, t) * a * std::sin(phi) / (pi * a * a) * dphi);
      q.owner.push_back(j);
    }
  }
  // On the disk (r <= a): the full circles t < a - r, then the arcs t = a + r cos(phi).
  for (std::size_t j = 0; j < r_mm.size(); ++j) {
    const double r = r_mm[j];
    if (r > a) continue;
    const double inner = a - r;
    for (int n = 0; n < kQdDiskNodes; ++n) {
      if (inner > 0) {
        const double t = inner * gl.x[n];
        q.t.push_back(t);
        q.weight.push_back(2 * t / (a * a) * inner * gl.w[n]);
        q.owner.push_back(j);
      }
      if (r > 0) {
        const double phi = pi * gl.x[n], t = a + r * std::cos(phi);
        q.t.push_back(t);
        q.weight.push_back(2 * t * theta(r, t) * r * std::sin(phi) / (pi * a * a) * pi * gl.w[n]);
        q.owner.push_back(j);
      }
    }
  }
  return q;
}

}  // namespace detail

std::vector<double> qd_profile(double albedo, double sigma_t_per_mm, double eta, double thickness_mm,
                               std::span<const double> r_mm) {
  const QdGaussians<double> g = qd_gaussians(albedo, sigma_t_per_mm, eta, thickness_mm);
  std::vector<double> out(r_mm.size());
  g.profile(r_mm, out.data());
  return out;
}

std::vector<double> qd_disk_profile(double albedo, double sigma_t_per_mm, double eta, double thickness_mm,
                                    double source_radius_mm, std::span<const double> r_mm) {
  require(std::isfinite(source_radius_mm) && source_radius_mm >= 0, "source_radius_mm", source_radius_mm,
          "must be finite and >= 0");
  if (source_radius_mm == 0) return qd_profile(albedo, sigma_t_per_mm, eta, thickness_mm, r_mm);
  const QdGaussians<double> g = qd_gaussians(albedo, sigma_t_per_mm, eta, thickness_mm);
  std::vector<double> out(r_mm.size());
  g.disk_profile(r_mm, source_radius_mm, out.data());
  return out;
}

}  // namespace appfab::optics
