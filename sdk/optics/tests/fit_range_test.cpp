#include "appfab/optics/fit_range.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "appfab/core/error.h"

namespace appfab::optics {
namespace {

struct Samples {
  std::vector<double> r, v, s;
};

// log(r R) = −0.4 r exactly (eq. 3.8), with relative noise rel on every sample, stated as its 1σ.
Samples noisy_line(double rel, std::uint64_t seed) {
  Samples p;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (double r = 1.0; r <= 12.0; r += 0.1) {
    const double v = std::exp(-0.4 * r) / r;
    p.r.push_back(r);
    p.v.push_back(v * std::exp(rel * normal(rng)));
    p.s.push_back(rel * v);
  }
  return p;
}

// Scatter that the stated noise explains is not a reason to shrink: a straight profile with 10 %
// noise (twice the 0.05 tolerance) keeps (nearly) all of its 11 mm. A rule blind to the noise (RMS
// of the log residuals <= 0.05) shrank such a profile to its shortest window.
TEST(FitRange, NoiseThatTheSigmasExplainKeepsTheWholeProfile) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const Samples p = noisy_line(0.10, seed);
    const FitRange f = find_fit_range(p.r, p.v, p.s, FitRangeOptions{});
    ASSERT_TRUE(f.found) << f.source;
    EXPECT_GT(f.range_mm[1] - f.range_mm[0], 9.0) << seed << ": " << f.range_mm[0] << "–" << f.range_mm[1];
    EXPECT_NEAR(f.slope_per_mm, -0.4, 0.03) << seed;
    EXPECT_LE(f.rms, 1.0);
  }
  // The same scatter without its sigmas is curvature as far as the rule can tell.
  Samples blind = noisy_line(0.10, 1);
  for (double& s : blind.s) s = 0;
  const FitRange f = find_fit_range(blind.r, blind.v, blind.s, FitRangeOptions{});
  EXPECT_LT(f.range_mm[1] - f.range_mm[0], 9.0);
}

// The usable samples end where the profile first sinks under min_snr · sigma: a later sample that
// noise lifts above it is not used.
TEST(FitRange, UsableSamplesEndAtTheFirstOneInTheNoise) {
  Samples p = noisy_line(0.0, 1);
  for (std::size_t i = 0; i < p.r.size(); ++i) p.s[i] = 1e-3 * p.v[i];
  const std::size_t k = 60;  // r = 7 mm
  p.s[k] = p.v[k];           // SNR 1
  const FitRange f = find_fit_range(p.r, p.v, p.s, FitRangeOptions{});
  ASSERT_TRUE(f.found);
  EXPECT_NEAR(f.range_mm[1], p.r[k - 1], 1e-12);
  EXPECT_EQ(f.samples, k);
}

TEST(FitRange, TooFewSamplesAndBadOptionsAreNamed) {
  const Samples p = noisy_line(0.0, 1);
  const std::vector<double> r(p.r.begin(), p.r.begin() + 5), v(p.v.begin(), p.v.begin() + 5),
      s(p.s.begin(), p.s.begin() + 5);
  const FitRange f = find_fit_range(r, v, s, FitRangeOptions{});
  EXPECT_FALSE(f.found);
  EXPECT_EQ(f.samples, 0u);
  EXPECT_NE(f.source.find("only 5 profile samples"), std::string::npos) << f.source;
  FitRangeOptions o;
  o.tolerance = std::nan("");
  try {
    find_fit_range(p.r, p.v, p.s, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tolerance"), std::string::npos) << e.what();
  }
  EXPECT_THROW(find_fit_range(p.r, p.v, s, FitRangeOptions{}), Error);  // lengths differ
}

}  // namespace
}  // namespace appfab::optics
