// The fit / recipe / dilution / bench commands, run as a user would (exit codes, files, errors).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "appfab/io/atomic_file.h"
#include "run_command.h"
#include "temp_dir.h"

namespace {
using appfab::testing::bin_path;
using appfab::testing::run_command;

TEST(FitCli, SynthFitRecipePredictAndDilutionChain) {
  const appfab::testing::TempDir tmp("appfab_fit_cli");
  const auto& dir = tmp.path;
  const std::string appfab = bin_path("appfab");
  appfab::write_file_atomic((dir / "c.json").string(), R"({"white": 0.002, "yellow": 0.0004})");
  auto r = run_command({appfab, "-q", "bench", "synth", "--concentrations", (dir / "c.json").string(),
                        "--thickness-mm", "30", "--photons", "5000", "--out", (dir / "m.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_command({appfab, "fit", "material", "--measurement", (dir / "m.json").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto fit = nlohmann::json::parse(r.out);
  ASSERT_EQ(fit["bands"].size(), 3u);
  for (const auto& b : fit["bands"]) {
    EXPECT_GT(b["albedo"].get<double>(), 0.9);
    EXPECT_LT(b["albedo"].get<double>(), 1.0);
    EXPECT_GT(b["sigma_t_per_mm"].get<double>(), 0.0);
  }
  // Recipe for the measured mixture with the true pigments; then preview it.
  r = run_command({appfab, "bench", "table-a3", "--out", (dir / "p.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_command({appfab, "-q", "recipe", "--pigments", (dir / "p.json").string(), "--target",
                   (dir / "m.json").string(), "--out", (dir / "r.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rec = nlohmann::json::parse(appfab::read_file((dir / "r.json").string()));
  EXPECT_EQ(rec["format"], "appfab.recipe");
  EXPECT_NEAR(rec["concentrations"]["white"].get<double>(), 0.002, 0.0006);
  EXPECT_TRUE(rec["prediction"].contains("appearance_distance"));
  EXPECT_EQ(rec["prediction"]["rho_weight"].get<double>(), 100.0);  // the default w_ρ (forward.h)
  // Eq. 3.7 as printed (w_ρ = 1) is one option away, and recorded in the recipe.
  r = run_command({appfab, "-q", "recipe", "--pigments", (dir / "p.json").string(), "--target",
                   (dir / "m.json").string(), "--rho-weight", "1", "--out", (dir / "r1.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(appfab::read_file((dir / "r1.json").string()))["prediction"]["rho_weight"]
                .get<double>(),
            1.0);
  r = run_command(
      {appfab, "fit", "material", "--measurement", (dir / "m.json").string(), "--rho-weight", "0"});
  EXPECT_EQ(r.exit_code, 2);  // not a positive number: a usage error
  r = run_command({appfab, "recipe", "predict", "--pigments", (dir / "p.json").string(), "--recipe",
                   (dir / "r.json").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["format"], "appfab.measurement");
  // Recipe with the true (Table A.3) pigments written out by a user.
  appfab::write_file_atomic((dir / "true.json").string(), R"({"format":"appfab.recipe","version":1,
      "name":"x","concentrations":{"white":0.002,"yellow":0.0004}})");
  r = run_command({appfab, "-q", "dilution", "--recipes", (dir / "true.json").string(), "--sample-g", "300",
                   "--out", (dir / "plan.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("final:x"), std::string::npos);
  const auto plan = nlohmann::json::parse(appfab::read_file((dir / "plan.json").string()));
  EXPECT_EQ(plan["format"], "appfab.dilution_plan");
  // Errors: a missing file names it and exits 1; a missing option exits 2.
  r = run_command({appfab, "fit", "material", "--measurement", (dir / "nope.json").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nope.json"), std::string::npos);
  r = run_command({appfab, "dilution"});
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
