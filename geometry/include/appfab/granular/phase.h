// Phase functions of the homogeneous medium that stands in for a granular aggregate (spec §5.1–5.2):
// Henyey-Greenstein or tabulated (the exit-direction distribution of a grain).
//
// Contract
//   PhaseFunction::henyey_greenstein(g): g in (-1, 1). PhaseFunction::tabulated(values): a density over
//   cos(theta) in [-1, 1] given as piecewise-constant values on values.size() equal bins (bin i covers
//   [-1 + 2i/n, -1 + 2(i+1)/n]); at least 2 bins, at most 1e6, every value finite and >= 0, not all 0;
//   it is normalised here. mean_cosine() is g (exact for both kinds: the table's bin means). density(mu)
//   is p(mu) per unit cos(theta) (integrates to 1 over [-1, 1]). sample_cos(u) maps u in (0, 1) to
//   cos(theta) distributed as p (HG: the inverse CDF of MCML eq. 3.28; table: bin by its CDF, uniform
//   within the bin). Errors: Error(kInvalidArgument) naming the field for any value out of range.
#pragma once

#include <vector>

namespace appfab::granular {

class PhaseFunction {
 public:
  enum class Kind { kHenyeyGreenstein, kTabulated };
  static PhaseFunction henyey_greenstein(double g);
  static PhaseFunction tabulated(const std::vector<double>& density_per_bin);
  PhaseFunction() = default;  // HG with g = 0 (isotropic)

  Kind kind() const { return kind_; }
  double mean_cosine() const { return g_; }
  double density(double mu) const;
  double sample_cos(double u) const;
  // The table (tabulated only): normalised densities per bin of cos(theta).
  const std::vector<double>& table() const { return density_; }

 private:
  Kind kind_ = Kind::kHenyeyGreenstein;
  double g_ = 0;
  std::vector<double> density_, cdf_;  // tabulated: n densities, n + 1 CDF values (cdf_[0] = 0)
};

}  // namespace appfab::granular
