// The lab's loop (spec §3.5.1, §3.9.2, §3.6) as a lab runs it, end to end on the virtual instrument,
// with no database JSON written by hand: design the database for Table 3.1's pigments (five bands) →
// measure every designed sample (measure --virtual, the recipe mixed into a virtual sample) →
// database build → fit pigments → a virtual target → recipe → its virtual replica → compare →
// database add → recipe --local → its replica → compare. Also the loop's bad inputs.
#include <gtest/gtest.h>

#include <filesystem>
#include <future>
#include <nlohmann/json.hpp>

#include "appfab/io/atomic_file.h"
#include "appfab/recipe/recipe.h"
#include "run_command.h"
#include "temp_dir.h"

namespace {
using appfab::testing::bin_path;
using appfab::testing::run_command;
namespace fs = std::filesystem;

const std::string kTable31 = std::string(APPFAB_TEST_DATA_DIR) + "/pigments/table_3_1.json";

// measure --virtual of recipe `recipe` mixed from Table 3.1 (QD rendering, noise off: the test checks
// the plumbing and the loop's logic; docs/fit_validation.md has the noisy studies).
appfab::testing::CommandResult measure(const fs::path& recipe, const fs::path& out, double thickness_mm,
                                       int seed) {
  return run_command({bin_path("appfab"), "-q", "measure", "--virtual", "--no-noise", "--pigments", kTable31,
                      "--recipe", recipe.string(), "--thickness-mm", std::to_string(thickness_mm), "--seed",
                      std::to_string(seed), "--out", out.string()});
}

double compare_total(const fs::path& target, const fs::path& replica) {
  const auto r = run_command(
      {bin_path("appfab"), "compare", "--target", target.string(), "--replica", replica.string(), "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["bands"].size(), 5u);
  double sum = 0;
  for (const auto& b : j["bands"]) sum += b["distance"]["total"].get<double>();
  EXPECT_NEAR(j["sum"]["total"].get<double>(), sum, 1e-12);
  EXPECT_NEAR(j["sum"]["total"].get<double>(),
              j["sum"]["rho"].get<double>() + j["sum"]["shape"].get<double>(), 1e-12);
  EXPECT_GE(j["colour"][0]["delta_e00"].get<double>(), 0.0);
  return j["sum"]["total"].get<double>();
}

TEST(LabLoop, DesignMeasureBuildFitRecipeCompareAddLocal) {
  const appfab::testing::TempDir tmp("appfab_lab_loop");
  const fs::path dir = tmp.path;
  const std::string appfab = bin_path("appfab");
  // §3.5.1 design for white, yellow and red (two levels each: the test's size), 30 mm samples.
  auto r = run_command({appfab, "database", "design", "--pigments", kTable31, "--use", "yellow,red",
                        "--levels", "2", "--white-levels", "2", "--thickness-mm", "30", "--out",
                        (dir / "design.json").string(), "--recipes-dir", (dir / "recipes").string(),
                        "--text-out", (dir / "plan.txt").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto design = nlohmann::json::parse(appfab::read_file((dir / "design.json").string()));
  ASSERT_EQ(design["samples"].size(), 6u);
  EXPECT_FALSE(design["dilution_plan"]["steps"].empty());
  // Every designed sample measured on the virtual instrument, two at a time.
  std::vector<std::string> build = {appfab,
                                    "-q",
                                    "database",
                                    "build",
                                    "--concentrations",
                                    (dir / "design.json").string(),
                                    "--out",
                                    (dir / "db.json").string(),
                                    "--measurement"};
  std::vector<std::future<appfab::testing::CommandResult>> runs;
  int seed = 10;
  for (const auto& s : design["samples"]) {
    const std::string name = s["name"];
    const fs::path out = dir / "m" / (name + ".json");
    build.push_back(out.string());
    runs.push_back(
        std::async(std::launch::async, measure, dir / "recipes" / (name + ".json"), out, 30.0, ++seed));
    if (runs.size() == 2) {
      for (auto& f : runs) {
        const auto res = f.get();
        ASSERT_EQ(res.exit_code, 0) << res.err;
      }
      runs.clear();
    }
  }
  for (auto& f : runs) ASSERT_EQ(f.get().exit_code, 0);
  r = run_command(build);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_command({appfab, "-q", "fit", "pigments", "--database", (dir / "db.json").string(), "--out",
                   (dir / "pigments.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // A dark, thin target like the spec's Silicone Mixture 2 (Table 3.2: yellow 0.2 %, red 0.003 %, no
  // white), 10 mm: the database holds 30 mm samples with white.
  appfab::recipe::Recipe truth;
  truth.name = "mixture-2";
  truth.concentrations = {{"yellow", 0.002}, {"red", 0.00003}};
  truth.thickness_mm = 10;
  appfab::recipe::write_recipe((dir / "truth.json").string(), truth);
  ASSERT_EQ(measure(dir / "truth.json", dir / "target.json", 10, 3).exit_code, 0);

  r = run_command({appfab, "-q", "recipe", "--pigments", (dir / "pigments.json").string(), "--target",
                   (dir / "target.json").string(), "--out", (dir / "global.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(measure(dir / "global.json", dir / "replica_global.json", 10, 4).exit_code, 0);
  const double global_distance = compare_total(dir / "target.json", dir / "replica_global.json");

  // The replica joins the database with the concentrations it was mixed with (§3.9.2).
  r = run_command({appfab, "-q", "database", "add", "--database", (dir / "db.json").string(), "--measurement",
                   (dir / "replica_global.json").string(), "--recipe", (dir / "global.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto db = nlohmann::json::parse(appfab::read_file((dir / "db.json").string()));
  ASSERT_EQ(db["samples"].size(), 7u);
  EXPECT_EQ(db["samples"][6]["dilution_set"], "replica");
  EXPECT_TRUE(db["samples"][6]["measurement"]["provenance"].contains("database_add"));

  r = run_command({appfab, "-q", "recipe", "--local", "--database", (dir / "db.json").string(), "--pigments",
                   (dir / "pigments.json").string(), "--target", (dir / "target.json").string(), "--out",
                   (dir / "local.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto local = nlohmann::json::parse(appfab::read_file((dir / "local.json").string()));
  const auto& scores = local["prediction"]["score_per_round"];
  ASSERT_FALSE(scores.empty());
  // The accepted candidate is the best-scored one, never one a later round made worse.
  const int accepted = local["prediction"]["accepted_round"];
  for (const auto& s : scores) EXPECT_LE(scores[accepted].get<double>(), s.get<double>());
  ASSERT_EQ(measure(dir / "local.json", dir / "replica_local.json", 10, 5).exit_code, 0);
  const double local_distance = compare_total(dir / "target.json", dir / "replica_local.json");
  RecordProperty("global_distance", std::to_string(global_distance));
  RecordProperty("local_distance", std::to_string(local_distance));
  EXPECT_LE(local_distance, global_distance);
  EXPECT_LT(global_distance, 0.01);  // the loop reproduces the target (spec's real targets: 0.00644 mean)

  // The replicas' weighing plan (§3.8).
  r = run_command({appfab, "dilution", "--recipes", (dir / "global.json").string(),
                   (dir / "local.json").string(), "--out", (dir / "replica_plan.json").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;

  // Bad inputs. Different thickness: the 10 mm target against a 30 mm database sample.
  const fs::path sample30 = dir / "m" / (design["samples"][0]["name"].get<std::string>() + ".json");
  r = run_command(
      {appfab, "compare", "--target", (dir / "target.json").string(), "--replica", sample30.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("thickness_mm"), std::string::npos) << r.err;
  // Different bands: a three-band (Table A.3) synthetic measurement.
  appfab::recipe::Recipe three;
  three.name = "three";
  three.concentrations = {{"white", 0.002}};
  appfab::recipe::write_recipe((dir / "three_recipe.json").string(), three);
  r = run_command({appfab, "-q", "bench", "synth", "--concentrations", (dir / "three_recipe.json").string(),
                   "--thickness-mm", "10", "--photons", "2000", "--out", (dir / "three.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_command({appfab, "compare", "--target", (dir / "target.json").string(), "--replica",
                   (dir / "three.json").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("band"), std::string::npos) << r.err;
  // A replica whose recipe names a pigment the database does not hold: the file stays as it was.
  const std::string before = appfab::read_file((dir / "db.json").string());
  appfab::recipe::Recipe blue = truth;
  blue.name = "with-blue";
  blue.concentrations["blue"] = 0.0001;
  appfab::recipe::write_recipe((dir / "blue.json").string(), blue);
  r = run_command({appfab, "database", "add", "--database", (dir / "db.json").string(), "--measurement",
                   (dir / "replica_local.json").string(), "--recipe", (dir / "blue.json").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("concentrations.blue: unknown pigment"), std::string::npos) << r.err;
  EXPECT_EQ(appfab::read_file((dir / "db.json").string()), before);
  // The same sample twice.
  r = run_command({appfab, "database", "add", "--database", (dir / "db.json").string(), "--measurement",
                   (dir / "replica_global.json").string(), "--recipe", (dir / "global.json").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("already in the database"), std::string::npos) << r.err;
  EXPECT_EQ(appfab::read_file((dir / "db.json").string()), before);
  // A design whose limits cannot be met: 5 mm samples never reach an optical thickness of 10 at 0.05 % white.
  r = run_command({appfab, "database", "design", "--pigments", kTable31, "--thickness-mm", "5", "--out",
                   (dir / "design5.json").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("optical thickness"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "design5.json"));
}

}  // namespace
