// The §3.5.2 fitting interval (eq. 3.9, Fig. 3.5): shrink until a line fits log(r R̄_d) (eq. 3.8)
// within the tolerance and the noise.
#include "appfab/optics/fit_range.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "appfab/core/error.h"

namespace appfab::optics {

void FitRangeOptions::validate() const {
  require(std::isfinite(min_snr) && min_snr >= 0, "FitRangeOptions.min_snr", min_snr, "must be >= 0");
  require(std::isfinite(tolerance) && tolerance > 0, "FitRangeOptions.tolerance", tolerance, "must be > 0");
  require(std::isfinite(noise_k) && noise_k >= 0, "FitRangeOptions.noise_k", noise_k, "must be >= 0");
  require(std::isfinite(max_end_deviation) && max_end_deviation > 0, "FitRangeOptions.max_end_deviation",
          max_end_deviation, "must be > 0");
  require(min_samples >= 3, "FitRangeOptions.min_samples", min_samples, "must be >= 3");
  require(std::isfinite(min_length_mm) && min_length_mm > 0, "FitRangeOptions.min_length_mm", min_length_mm,
          "must be > 0");
}

FitRange find_fit_range(std::span<const double> r_mm, std::span<const double> value,
                        std::span<const double> sigma, const FitRangeOptions& o) {
  o.validate();
  require(r_mm.size() == value.size() && r_mm.size() == sigma.size(),
          "find_fit_range: r_mm, value and sigma differ in length");
  auto usable = [&](std::size_t i) {
    return r_mm[i] > 0 && value[i] > 0 && value[i] > o.min_snr * sigma[i] && std::isfinite(value[i]);
  };
  // 1. The contiguous run of usable samples from the first one.
  std::size_t first = 0;
  while (first < r_mm.size() && !usable(first)) ++first;
  std::size_t end = first;
  while (end < r_mm.size() && usable(end)) ++end;
  std::vector<double> x, y, w;  // r, log(r R) (eq. 3.8), 1 / a²
  x.reserve(end - first);
  y.reserve(end - first);
  w.reserve(end - first);
  const double tol2 = o.tolerance * o.tolerance;
  for (std::size_t i = first; i < end; ++i) {
    const double s_log = o.noise_k * std::max(0.0, sigma[i]) / value[i];
    x.push_back(r_mm[i]);
    y.push_back(std::log(r_mm[i] * value[i]));
    w.push_back(1.0 / (tol2 + s_log * s_log));
  }
  FitRange out;
  if (x.size() < static_cast<std::size_t>(o.min_samples) || x.size() < 3) {
    out.source = "no fitting range: only " + std::to_string(x.size()) +
                 " profile samples above the noise (need " + std::to_string(o.min_samples) + ")";
    return out;
  }
  // 2-3. Shrink [lo, hi) one end sample at a time. The window's weighted sums, shifted by a
  // reference sample (x0, y0) so they stay well conditioned, are updated in O(1) per dropped sample
  // and recomputed from scratch whenever the window has halved since the last recomputation.
  std::size_t lo = 0, hi = x.size();
  double x0 = 0, y0 = 0, s0 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  std::size_t recomputed_width = 0;
  auto accumulate = [&](std::size_t i, double sign) {
    const double u = x[i] - x0, v = y[i] - y0, wi = sign * w[i];
    s0 += wi, sx += wi * u, sy += wi * v, sxx += wi * u * u, sxy += wi * u * v, syy += wi * v * v;
  };
  auto recompute = [&] {
    const std::size_t mid = lo + (hi - lo) / 2;
    x0 = x[mid], y0 = y[mid];
    s0 = sx = sy = sxx = sxy = syy = 0;
    for (std::size_t i = lo; i < hi; ++i) accumulate(i, 1.0);
    recomputed_width = hi - lo;
  };
  recompute();
  double slope = 0, intercept = 0, q = 0;
  bool met = false;
  while (true) {
    if (2 * (hi - lo) <= recomputed_width) recompute();
    const double mx = sx / s0, my = sy / s0;
    const double cxx = sxx - s0 * mx * mx, cxy = sxy - s0 * mx * my, cyy = syy - s0 * my * my;
    require(cxx > 0, "find_fit_range: all radii in the window are equal");
    slope = cxy / cxx;
    intercept = my - slope * mx;  // in the shifted coordinates
    q = std::sqrt(std::max(0.0, cyy - slope * cxy) / static_cast<double>(hi - lo));
    auto deviation = [&](std::size_t i) {
      return std::abs((y[i] - y0) - (intercept + slope * (x[i] - x0))) * std::sqrt(w[i]);
    };
    const double dev_lo = deviation(lo), dev_hi = deviation(hi - 1);
    met = q <= 1 && std::max(dev_lo, dev_hi) <= o.max_end_deviation;
    if (met) break;
    const bool drop_lo = dev_lo >= dev_hi;
    const std::size_t n_after = hi - lo - 1;
    const double length_after = drop_lo ? x[hi - 1] - x[lo + 1] : x[hi - 2] - x[lo];
    if (n_after < static_cast<std::size_t>(o.min_samples) || length_after < o.min_length_mm) break;
    if (drop_lo) {
      accumulate(lo, -1.0);
      ++lo;
    } else {
      --hi;
      accumulate(hi, -1.0);
    }
  }
  out.found = met;
  out.range_mm = {x[lo], x[hi - 1]};
  out.slope_per_mm = slope;
  out.rms = q;
  out.samples = hi - lo;
  for (std::size_t i = lo; i < hi; ++i)
    out.max_residual = std::max(out.max_residual, std::abs((y[i] - y0) - (intercept + slope * (x[i] - x0))));
  char why[160];
  std::snprintf(why, sizeof why,
                "no fitting range: log(r R) is not straight within tolerance over >= %d samples and %g mm",
                o.min_samples, o.min_length_mm);
  out.source = out.found ? "auto" : why;
  return out;
}

}  // namespace appfab::optics
