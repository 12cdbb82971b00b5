// Phase functions (phase.h).
#include "appfab/granular/phase.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "appfab/core/error.h"

namespace appfab::granular {

PhaseFunction PhaseFunction::henyey_greenstein(double g) {
  require(g > -1 && g < 1, "phase.g", g, "must be in (-1, 1)");
  PhaseFunction p;  // default: HG g = 0
  p.kind_ = Kind::kHenyeyGreenstein;
  p.g_ = g;
  p.density_.clear();
  p.cdf_.clear();
  return p;
}

PhaseFunction PhaseFunction::tabulated(const std::vector<double>& values) {
  require(values.size() >= 2 && values.size() <= 1000000, "phase.table", double(values.size()),
          "needs 2 to 1e6 bins of cos(theta)");
  double sum = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    require(std::isfinite(values[i]) && values[i] >= 0, "phase.table[" + std::to_string(i) + "]", values[i],
            "must be finite and >= 0");
    sum += values[i];
  }
  require(sum > 0, "phase.table", sum, "must not be all 0");
  PhaseFunction p;  // default: HG g = 0
  p.kind_ = Kind::kTabulated;
  const double n = double(values.size()), width = 2 / n;
  p.density_.resize(values.size());
  p.cdf_.assign(values.size() + 1, 0.0);
  double g = 0, acc = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double mass = values[i] / sum;
    p.density_[i] = mass / width;
    acc += mass;
    p.cdf_[i + 1] = acc;
    g += mass * (-1 + width * (double(i) + 0.5));  // bin mean of mu under a constant density
  }
  p.cdf_.back() = 1;
  p.g_ = g;
  return p;
}

double PhaseFunction::density(double mu) const {
  if (kind_ == Kind::kHenyeyGreenstein) {
    const double t = 1 + g_ * g_ - 2 * g_ * mu;
    return 0.5 * (1 - g_ * g_) / (t * std::sqrt(t));
  }
  const double n = double(density_.size());
  const std::size_t i = std::size_t(std::clamp((mu + 1) * 0.5 * n, 0.0, n - 1));
  return density_[i];
}

double PhaseFunction::sample_cos(double u) const {
  if (kind_ == Kind::kHenyeyGreenstein) {
    if (g_ == 0) return 2 * u - 1;
    const double t = (1 - g_ * g_) / (1 - g_ + 2 * g_ * u);  // MCML eq. 3.28
    return std::clamp((1 + g_ * g_ - t * t) / (2 * g_), -1.0, 1.0);
  }
  const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
  const std::size_t i = std::min<std::size_t>(std::size_t(std::max<std::ptrdiff_t>(it - cdf_.begin() - 1, 0)),
                                              density_.size() - 1);
  const double lo = cdf_[i], hi = cdf_[i + 1];
  const double f = hi > lo ? (u - lo) / (hi - lo) : 0.5;
  const double width = 2 / double(density_.size());
  return std::clamp(-1 + width * (double(i) + f), -1.0, 1.0);
}

}  // namespace appfab::granular
