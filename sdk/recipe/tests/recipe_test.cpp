#include "appfab/recipe/recipe.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "error_of.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab::recipe {
namespace {

TEST(Recipe, RoundTripsAndValidates) {
  const auto path =
      std::filesystem::temp_directory_path() / ("appfab_recipe_" + std::to_string(::getpid()) + ".json");
  Recipe r;
  r.name = "milk";
  r.concentrations = {{"white", 0.0035}, {"yellow", 0.0002}};
  r.thickness_mm = 10;
  r.prediction = {{"appearance_distance", 0.001}};
  write_recipe(path.string(), r);
  const Recipe s = read_recipe(path.string());
  EXPECT_EQ(s.name, "milk");
  EXPECT_EQ(s.concentrations, r.concentrations);
  EXPECT_EQ(s.thickness_mm, 10);
  EXPECT_EQ(s.prediction["appearance_distance"], 0.001);

  Recipe bad = r;
  bad.concentrations["red"] = 0.2;  // above the 5 % master batch
  EXPECT_THROW(write_recipe(path.string(), bad), Error);
  EXPECT_EQ(read_recipe(path.string()).concentrations.size(), 2u);  // old file intact

  write_file_atomic(path.string(), R"({"format":"appfab.recipe","version":9,"concentrations":{}})");
  try {
    read_recipe(path.string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos);
  }
  std::filesystem::remove(path);
}

// The reader's messages name the file and the field (appfab/io/json_fields.h).
TEST(Recipe, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  Recipe r;
  r.name = "milk";
  r.concentrations = {{"white", 0.0035}, {"yellow", 0.0002}};
  r.thickness_mm = 10;
  nlohmann::json good;
  to_json(good, r);
  const appfab::testing::TempDir dir("recipe_reader");
  appfab::testing::expect_reader_errors({dir / "recipe.json", good, "appfab.recipe", kRecipeFormatVersion,
                                         "/concentrations", "/concentrations/yellow"},
                                        [](const std::string& p) { read_recipe(p); });
  nlohmann::json j = good;
  j["concentrations"]["white"] = 0.5;
  appfab::testing::write_json(dir / "recipe.json", j);
  EXPECT_EQ(appfab::testing::error_of([&] { read_recipe(dir / "recipe.json"); }),
            "'" + (dir / "recipe.json") + "': concentrations.white: 0.5: must be in [0, 0.05]");
}

}  // namespace
}  // namespace appfab::recipe
