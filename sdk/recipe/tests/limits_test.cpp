// Dilution weights are bench weights (recipe/dilution.h, kMaxWeightG; docs/conventions.md).
#include <gtest/gtest.h>

#include <limits>

#include "appfab/core/error.h"
#include "appfab/recipe/dilution.h"
#include "make_recipe.h"

namespace appfab::recipe {
namespace {

using testing::make;

std::string error_of_plan(const DilutionOptions& o) {
  try {
    plan_dilutions({make("r", {{"white", 0.0035}})}, o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// 1e308 g: mix_g = sample_g * 10 / 11 overflowed to inf, every fraction of it was 0, and the
// choice of dilution level (halve while master / 2^k >= 2 n c') never ended.
TEST(DilutionLimits, WeightsBeyondABenchAreRefused) {
  for (double g :
       {1e308, 1e6, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    DilutionOptions o;
    o.sample_g = g;
    const std::string msg = error_of_plan(o);
    EXPECT_NE(msg.find("sample_g = "), std::string::npos) << g << ": " << msg;
    EXPECT_NE(msg.find("at most 100000 g"), std::string::npos) << g << ": " << msg;
  }
  DilutionOptions o;
  o.master_batch_g = 1e300;
  EXPECT_NE(error_of_plan(o).find("master_batch_g = 1e+300"), std::string::npos) << error_of_plan(o);
  o = DilutionOptions{};
  o.sample_g = 1e5;  // kMaxWeightG
  o.master_batch_g = 1e5;
  EXPECT_EQ(error_of_plan(o), "");  // a 100 kg sample (from 100 kg master batches) is still planned
}

}  // namespace
}  // namespace appfab::recipe
