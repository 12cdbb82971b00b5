// Bad inputs through the command line: a reader's refusal reaches the user as "appfab: error: ..."
// naming the file, with exit status 1 — for a directory, a device, a deeply nested file and two
// files whose band centres do not agree.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "appfab/fit/pigments.h"
#include "appfab/recipe/recipe.h"
#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {

struct CliCase {
  std::string name;
  std::vector<std::string> args;  // "{F}" stands for the hostile file
  std::string file_kind;          // "dir", "dev_zero", "deep"
  std::string says;
};

TEST(CliBadInput, ReaderErrorsNameTheFileAndExit1) {
  TempDir dir("appfab_cli_bad_inputs");
  const std::string folder = dir / "a_folder.json";
  std::filesystem::create_directories(folder);
  const std::string deep = dir / "deep.json";
  std::ofstream(deep) << "{\"format\": \"appfab.measurement\", \"version\": 1, \"provenance\": "
                      << std::string(100000, '[') << std::string(100000, ']') << "}";
  const std::vector<CliCase> cases = {
      {"measurement_is_a_directory", {"fit", "material", "--measurement", "{F}"}, "dir", "is a directory"},
      {"measurement_is_dev_zero",
       {"fit", "material", "--measurement", "{F}"},
       "dev_zero",
       "not a regular file"},
      {"measurement_nested_100000_deep", {"fit", "material", "--measurement", "{F}"}, "deep", "nests deeper"},
      {"pigments_is_a_directory",
       {"recipe", "--pigments", "{F}", "--target", "{F}"},
       "dir",
       "is a directory"},
      {"program_is_dev_zero", {"device", "program", "--check", "{F}"}, "dev_zero", "not a regular file"},
      {"program_nested_100000_deep", {"device", "program", "--check", "{F}"}, "deep", "nests deeper"},
  };
  for (const auto& c : cases) {
    const std::string file = c.file_kind == "dir" ? folder : c.file_kind == "deep" ? deep : "/dev/zero";
    std::vector<std::string> argv{appfab()};
    for (const auto& a : c.args) argv.push_back(a == "{F}" ? file : a);
    const CommandResult r = run_command(argv);
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find("appfab: error: "), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find("'" + file + "'"), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.name << ": " << r.err;
  }
}

// The virtual bench's concentrations file ({pigment: fraction}, no format header) names the file and
// the pigment whose fraction is not a number (appfab/io/json_fields.h).
TEST(CliBadInput, BenchConcentrationsNameTheFileAndThePigment) {
  TempDir dir("appfab_cli_bench_concentrations");
  const std::string pigments = dir / "pigments.json", conc = dir / "c.json";
  fit::write_pigments(pigments, fit::table_a3_pigments());
  for (const auto& [text, says] : std::vector<std::pair<std::string, std::string>>{
           {R"({"white": 0.002, "red": null})", "red: must be a finite number, got null (NaN or infinity)"},
           {R"({"white": "0.002"})", "white: must be a number, got string \"0.002\""},
       }) {
    std::ofstream(conc) << text;
    const CommandResult r =
        run_command({appfab(), "bench", "synth", "--pigments", pigments, "--concentrations", conc,
                     "--thickness-mm", "30", "--photons", "2000", "--out", dir / "m.json"});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("appfab: error: '" + conc + "': " + says), std::string::npos) << r.err;
  }
}

// Pigments measured at 400/500/600 nm applied to a target at 465/530/630 nm (both valid files).
TEST(CliBadInput, RecipeRefusesPigmentsAtOtherBandCentres) {
  TempDir dir("appfab_cli_band_centres");
  const std::string pigments = dir / "pigments.json", recipe_path = dir / "r.json", target = dir / "t.json";
  fit::write_pigments(pigments, fit::table_a3_pigments());
  recipe::Recipe r;
  r.name = std::string("t");  // not = "t": GCC 12 -O3 reports a false -Wrestrict on that assignment
  r.concentrations = {{"white", 1e-3}, {"red", 1e-4}};
  r.thickness_mm = 10;
  recipe::write_recipe(recipe_path, r);
  const CommandResult p = run_command(
      {appfab(), "recipe", "predict", "--pigments", pigments, "--recipe", recipe_path, "--out", target});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  fit::PigmentSet other = fit::table_a3_pigments();
  other.band_centres_nm = {400, 500, 600};
  const std::string other_path = dir / "pigments_400.json";
  fit::write_pigments(other_path, other);
  const CommandResult bad = run_command({appfab(), "recipe", "--pigments", other_path, "--target", target});
  EXPECT_EQ(bad.exit_code, 1) << bad.err;
  EXPECT_NE(
      bad.err.find("band 0: 400 nm in pigments '" + other_path + "' but 465 nm in target '" + target + "'"),
      std::string::npos)
      << bad.err;
}

}  // namespace
}  // namespace appfab::testing
