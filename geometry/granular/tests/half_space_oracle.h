// The exact oracle of the granular tests: the total reflectance of an isotropically scattering,
// index-matched half-space under a normal pencil beam, from Chandrasekhar's H-function.
#pragma once

#include <algorithm>
#include <boost/math/quadrature/gauss.hpp>
#include <cmath>
#include <vector>

namespace appfab::granular::testing {

// Chandrasekhar's H-function for isotropic scattering, from its integral equation
//   1 / H(mu) = sqrt(1 - alpha) + (alpha / 2) ∫_0^1 mu' H(mu') / (mu + mu') dmu'
// (Chandrasekhar 1960, Radiative Transfer, eq. V.(40); the form that converges fast near alpha = 1),
// iterated on 64 Gauss-Legendre nodes on [0, 1] until it stops changing; H(1) from the converged nodes.
inline double chandrasekhar_h1(double alpha) {
  using Q = boost::math::quadrature::gauss<double, 64>;
  std::vector<double> mu, wt;
  for (std::size_t i = 0; i < Q::abscissa().size(); ++i) {
    const double x = Q::abscissa()[i], w = Q::weights()[i];
    mu.push_back(0.5 * (1 + x)), wt.push_back(0.5 * w);
    if (x != 0) mu.push_back(0.5 * (1 - x)), wt.push_back(0.5 * w);
  }
  std::vector<double> h(mu.size(), 1.0), next(mu.size());
  const double s = std::sqrt(1 - alpha);
  auto rhs = [&](double m) {
    double sum = 0;
    for (std::size_t j = 0; j < mu.size(); ++j) sum += wt[j] * mu[j] * h[j] / (m + mu[j]);
    return 1 / (s + 0.5 * alpha * sum);
  };
  for (int it = 0; it < 200000; ++it) {
    double change = 0;
    for (std::size_t i = 0; i < mu.size(); ++i) {
      next[i] = rhs(mu[i]);
      change = std::max(change, std::fabs(next[i] - h[i]));
    }
    h.swap(next);
    if (change < 1e-14) break;
  }
  return rhs(1.0);
}

// Exact total reflectance of an isotropically scattering, index-matched half-space under a normal
// pencil beam: R = 1 - H(1) sqrt(1 - alpha) (Chandrasekhar 1960 §V; van de Hulst 1980).
inline double exact_half_space_reflectance(double alpha) {
  return 1 - chandrasekhar_h1(alpha) * std::sqrt(1 - alpha);
}

}  // namespace appfab::granular::testing
