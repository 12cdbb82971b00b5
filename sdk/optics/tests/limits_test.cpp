// Work limits and non-finite inputs of the optics (docs/conventions.md, "Work limits").
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "appfab/core/error.h"
#include "appfab/optics/mc.h"
#include "appfab/optics/qd.h"
#include "appfab/optics/validation.h"
#include "error_of.h"

namespace appfab::optics {
namespace {

using appfab::testing::error_of;

McSlab slab() { return McSlab{{McLayer{0.9, 1.0, 0.0, 1.41, 2.0}}, 1.0, 1.0}; }

// A count of 2^64 - 5 (a wrapped -5) was accepted and traced as no photons at all.
TEST(OpticsLimits, PhotonCountsAboveTheStatedMaximumAreRefused) {
  McOptions o;
  o.photons = 10000000001ULL;  // kMaxMcPhotons + 1
  std::string msg = error_of([&] { run_mc(slab(), McSource{}, o); });
  EXPECT_NE(msg.find("McOptions.photons = 10000000001: must be in [1, 1e10]"), std::string::npos) << msg;
  o.photons = static_cast<std::uint64_t>(-5);
  msg = error_of([&] { run_mc(slab(), McSource{}, o); });
  EXPECT_NE(msg.find("McOptions.photons"), std::string::npos) << msg;
  o.photons = 1000;
  EXPECT_EQ(error_of([&] { run_mc(slab(), McSource{}, o); }), "");

  ValidationOptions v;
  v.out_dir = ::testing::TempDir() + "/never_made";
  v.photons = static_cast<std::uint64_t>(-1);  // ran for ever
  msg = error_of([&] { run_validation(v); });
  EXPECT_NE(msg.find("ValidationOptions.photons"), std::string::npos) << msg;
}

// sigma_t = 1e308 gave a NaN total (printed as "total": null with exit 0).
TEST(OpticsLimits, ExtinctionOutsideTheProfilesRangeIsAnErrorNotNan) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double st : {1e308, 1e200, 1e10, 1e-10, 1e-300}) {
    const std::string msg = error_of([&] { qd_total(0.9, st, 1.41, inf); });
    EXPECT_NE(msg.find("sigma_t_per_mm"), std::string::npos) << st << ": " << msg;
    EXPECT_NE(msg.find("[1e-9, 1e9]"), std::string::npos) << st << ": " << msg;
  }
  for (double st : {1e-9, 1.0, 1e9}) {  // the stated range [kQdMinSigmaTPerMm, kQdMaxSigmaTPerMm]
    EXPECT_TRUE(std::isfinite(qd_total(0.9, st, 1.41, inf))) << st;
    EXPECT_TRUE(std::isfinite(qd_total(0.9, st, 1.41, 20.0))) << st;
    const auto p = qd_profile(0.9, st, 1.41, 20.0, std::vector<double>{1.0 / st, 1.0});
    EXPECT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1])) << st;
  }
}

}  // namespace
}  // namespace appfab::optics
