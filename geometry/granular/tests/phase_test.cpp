// Phase functions (phase.h).
#include "appfab/granular/phase.h"

#include <gtest/gtest.h>

#include <cmath>

#include "appfab/core/error.h"
#include "appfab/optics/rng.h"

namespace appfab::granular {
namespace {

TEST(PhaseFunction, HenyeyGreensteinSamplesHaveMeanCosineG) {
  for (double g : {-0.5, 0.0, 0.3, 0.9}) {
    const PhaseFunction p = PhaseFunction::henyey_greenstein(g);
    optics::Rng rng(1, 0);
    double sum = 0, sum2 = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double mu = p.sample_cos(rng.uniform());
      sum += mu, sum2 += mu * mu;
    }
    const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
    EXPECT_NEAR(mean, g, 4 * se) << g;
    // The density integrates to 1 (midpoint rule, 20000 cells).
    double integral = 0;
    for (int i = 0; i < 20000; ++i) integral += p.density(-1 + (i + 0.5) / 10000.0) / 10000.0;
    EXPECT_NEAR(integral, 1.0, 2e-3) << g;
  }
}

TEST(PhaseFunction, TabulatedSamplesFollowTheTable) {
  // A two-level table: 3/4 of the mass forward (mu > 0), 1/4 backward: g = 0.75 * 0.5 - 0.25 * 0.5.
  const PhaseFunction p = PhaseFunction::tabulated({1, 3});
  EXPECT_DOUBLE_EQ(p.mean_cosine(), 0.25);
  EXPECT_DOUBLE_EQ(p.density(0.5), 0.75);
  EXPECT_DOUBLE_EQ(p.density(-0.5), 0.25);
  optics::Rng rng(2, 0);
  int forward = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) forward += p.sample_cos(rng.uniform()) > 0;
  EXPECT_NEAR(forward / double(n), 0.75, 4 * std::sqrt(0.75 * 0.25 / n));
}

TEST(PhaseFunction, RejectsBadTables) {
  EXPECT_THROW(PhaseFunction::henyey_greenstein(1.0), Error);
  EXPECT_THROW(PhaseFunction::tabulated({1.0}), Error);
  EXPECT_THROW(PhaseFunction::tabulated({0.0, 0.0}), Error);
  EXPECT_THROW(PhaseFunction::tabulated({1.0, -1.0}), Error);
  EXPECT_THROW(PhaseFunction::tabulated({1.0, NAN}), Error);
}

}  // namespace
}  // namespace appfab::granular
