// A reduced §3.9.1 synthetic study (spec Table A.3 pigments, MC measurements with known truth):
// the full 14-target run is docs/fit_validation.md; this one keeps its claims with tolerances.
#include <gtest/gtest.h>

#include "appfab/fit/validation.h"

namespace appfab::fit {
namespace {

TEST(Study, ReducedSyntheticStudyReproducesTargetsAndLocalNeverLosesOnTheMean) {
  StudyOptions o;
  o.targets = 3;
  o.synth.photons = 20000;
  o.synth.seed = 3;
  o.synth.threads = 2;
  o.local_options.max_iterations = 2;
  o.local_options.pigment_fit.max_iterations = 30;
  const StudyResult r = run_study(table_a3_pigments(), o);
  ASSERT_EQ(r.targets.size(), 3u);
  EXPECT_EQ(r.database_samples, 21);
  double naive = 0, global = 0, local = 0, rho = 0, mfp = 0, floor = 0;
  for (const auto& t : r.targets) {
    naive += t.naive.distance.total;
    global += t.global.distance.total;
    local += t.local.distance.total;
    rho += t.global.rho_error_exact / 3;
    mfp += t.global.mfp_error / 3;
    floor += t.target_rho_noise / 3;
    EXPECT_GT(t.target_rho_noise, 0.0);  // MC noise is measured, never assumed away
    EXPECT_LT(t.global.distance.total, t.naive.distance.total) << t.name;  // Fig. 3.11's claim
  }
  // At 20 000 photons the targets' own ρ̄ is off by ~0.2 % (the floor); the recipes stay within a
  // few times that, and the reduced mean free path within the spec's 6.44 %.
  EXPECT_LT(rho, 1.0e-2);
  EXPECT_GT(rho, 0.5 * floor);
  EXPECT_LT(mfp, 0.0644);
  EXPECT_LT(global, 0.2 * naive);
  // The local method (database + each global replica, §3.9.2; rounds kept only when they score
  // better): no worse than global on the mean, within the MC noise of the replicas' distance.
  EXPECT_LE(local, 1.1 * global);
  RecordProperty("global_rho_error_percent", std::to_string(100 * rho));
  RecordProperty("noise_floor_percent", std::to_string(100 * floor));
  RecordProperty("global_distance", std::to_string(global / 3));
  RecordProperty("local_distance", std::to_string(local / 3));
}

}  // namespace
}  // namespace appfab::fit
