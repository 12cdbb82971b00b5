// Concentrations, weights and synthetic-measurement sizes the fitters accept (docs/conventions.md).
#include <gtest/gtest.h>

#include <limits>

#include "appfab/core/error.h"
#include "appfab/fit/forward.h"
#include "appfab/fit/pigments.h"
#include "appfab/fit/single.h"
#include "appfab/fit/synthetic.h"
#include "error_of.h"

namespace appfab::fit {
namespace {

using appfab::testing::error_of;

// White 0.7 + black 0.7 left the base at -0.4 and bench synth wrote a measurement of it.
TEST(FitLimits, ConcentrationsAreFractionsThatLeaveABase) {
  const PigmentSet s = table_a3_pigments();
  std::string msg = error_of([&] { s.concentration_vector({{"white", 0.7}, {"black", 0.7}}); });
  EXPECT_NE(msg.find("sum of the pigment concentrations = 1.4: must be at most 1"), std::string::npos) << msg;
  msg = error_of([&] { s.concentration_vector({{"white", -0.1}}); });
  EXPECT_NE(msg.find("concentration of 'white' = -0.1"), std::string::npos) << msg;
  msg = error_of([&] { s.concentration_vector({{"red", std::numeric_limits<double>::quiet_NaN()}}); });
  EXPECT_NE(msg.find("concentration of 'red' = nan"), std::string::npos) << msg;
  const auto c = s.concentration_vector({{"white", 0.5}, {"black", 0.5}});
  EXPECT_EQ(c[static_cast<std::size_t>(s.base_index())], 0.0);
}

// r_max_mm = 1e300: ceil(r_max / bin) overflowed an int and the error named
// "r_max_mm = -214748364.8", a value nobody typed.
TEST(FitLimits, SyntheticProfilesNameTheRadiusTheUserGave) {
  SynthOptions o;
  o.r_max_mm = 1e300;
  std::string msg = error_of([&] { o.validate(); });
  EXPECT_NE(msg.find("r_max_mm = 1e+300: must be at most 100000 profile bins of bin_mm = 0.1 mm"),
            std::string::npos)
      << msg;
  EXPECT_EQ(msg.find("-214748364.8"), std::string::npos) << msg;
  o = SynthOptions{};
  o.photons = 10000000001ULL;  // optics::kMaxMcPhotons + 1
  msg = error_of([&] { o.validate(); });
  EXPECT_NE(msg.find("photons = 10000000001"), std::string::npos) << msg;
}

TEST(FitLimits, TheReflectanceWeightIsAFiniteNumberAboveZero) {
  for (double w :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), 0.0, -1.0}) {
    ForwardModel model;
    model.rho_weight = w;
    const std::string msg = error_of([&] { fit_material(model, Measurement{}, SingleFitOptions{}); });
    EXPECT_NE(msg.find("rho_weight = "), std::string::npos) << w << ": " << msg;
  }
}

}  // namespace
}  // namespace appfab::fit
