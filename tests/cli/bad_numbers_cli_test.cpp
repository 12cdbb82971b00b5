// Hostile numbers on the command line, one table per command family: wrapped negatives, NaN,
// absurd magnitudes, tiny steps, lists of the wrong length, missing options, outputs the file
// system refuses. Every case asserts the exit code (2: usage, the value cannot be an option's
// value at all; 1: a value out of its documented range) and that stderr names the option or field
// and the problem, and never shows an internal error, a crash or a library's log.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {

struct Case {
  std::vector<std::string> args;  // after "appfab"
  int exit_code;
  std::vector<std::string> err_has;  // every one must appear on stderr
};

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& a : v) s += (s.empty() ? "" : " ") + a;
  return s;
}

void expect_case(const Case& c) {
  std::vector<std::string> argv{appfab()};
  argv.insert(argv.end(), c.args.begin(), c.args.end());
  const CommandResult r = run_command(argv);
  const std::string what = "appfab " + joined(c.args);
  EXPECT_EQ(r.exit_code, c.exit_code) << what << "\nstderr: " << r.err;
  for (const auto& s : c.err_has)
    EXPECT_NE(r.err.find(s), std::string::npos) << what << ": no '" << s << "' in\n" << r.err;
  // Never an internal error, a raw library exception or a library's log lines.
  for (const char* s : {"internal error", "terminate called", "std::bad_alloc", "filesystem error",
                        "[json.exception", "residual_block", "Check failed"})
    EXPECT_EQ(r.err.find(s), std::string::npos) << what << ": '" << s << "' in\n" << r.err;
  // One message, not a dump: the error is the first line, or follows CLI11's usage line.
  EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 3) << what << "\n" << r.err;
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

class BadNumbers : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir = new TempDir("appfab_bad_numbers");
    write(*dir / "recipe.json",
          R"({"format": "appfab.recipe", "version": 1, "name": "r", "concentrations": {"white": 0.0035},
              "max_fraction": 0.05, "thickness_mm": 10})");
    write(*dir / "over_one.json", R"({"white": 0.7, "black": 0.7})");
    write(*dir / "one_white.json", R"({"white": 0.002})");
    nlohmann::json sample = nlohmann::json::parse(
        std::ifstream(std::string(APPFAB_TEST_DATA_DIR) + "/samples/virtual_silicone.json"));
    write(*dir / "sample.json", sample.dump());
    sample["model"] = "mc";
    sample["mc_photons"] = 1e15;
    write(*dir / "sample_1e15.json", sample.dump());
    write(*dir / "a_file", "not a folder\n");
    auto r = run_command({appfab(), "cam", "testsurface", "--kind", "flat", "--size-mm", "10", "--pixel-mm",
                          "0.05", "--out", *dir / "flat.exr"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_command({appfab(), "bench", "table-a3", "--out", *dir / "pigments.json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_command({appfab(), "bench", "synth", "--concentrations", *dir / "one_white.json", "--photons",
                     "2000", "--out", *dir / "target.json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // A reflectance of 1.99 in every band: above what the rho table reaches (eq. 3.2).
    nlohmann::json t = nlohmann::json::parse(std::ifstream(*dir / "target.json"));
    for (auto& b : t["bands"]) b["rho"] = 1.99;
    write(*dir / "target_rho199.json", t.dump());
    // The same within its (large) noise of the rho table's maximum, with recorded fit ranges: the
    // fit goes to albedo 1 and sigma_t ~ 4e4 /mm and the mixture's Jacobian is not finite in Ceres.
    const double ranges_mm[3][2] = {{2.45, 4.45}, {2.05, 4.15}, {1.85, 3.85}};
    for (std::size_t b = 0; b < 3; ++b) {
      t["bands"][b]["rho_sigma"] = 0.2;
      t["bands"][b]["fit_range_mm"] = {ranges_mm[b][0], ranges_mm[b][1]};
    }
    write(*dir / "target_ceres_fails.json", t.dump());
  }
  static void TearDownTestSuite() {
    delete dir;
    dir = nullptr;
  }
  static std::string at(const std::string& name) { return *dir / name; }
  static TempDir* dir;
};
TempDir* BadNumbers::dir = nullptr;

// Unsigned counts: strtoull wraps "-5" to 2^64 - 5 (optics mc ran "0 photons" and printed zeros;
// optics validate ran for ever). Photon counts have a stated maximum, 1e10 (optics/mc.h).
TEST_F(BadNumbers, OpticsPhotonCountsAndNan) {
  const std::vector<Case> cases = {
      {{"optics", "mc", "--albedo", "0.9", "--photons", "-5"}, 2, {"--photons", "negative"}},
      {{"optics", "validate", "--photons", "-1", "--out", at("v")}, 2, {"--photons", "negative"}},
      {{"optics", "mc", "--albedo", "0.9", "--seed", "-1"}, 2, {"--seed", "negative"}},
      {{"optics", "mc", "--albedo", "0.9", "--photons", "0x10"}, 2, {"--photons", "not a whole number"}},
      {{"optics", "mc", "--albedo", "0.9", "--photons", "20000000000"}, 1, {"photons", "1e10"}},
      {{"optics", "validate", "--photons", "20000000000", "--out", at("v")}, 1, {"photons", "1e10"}},
      {{"optics", "mc", "--albedo", "nan"}, 2, {"--albedo", "NaN"}},
      {{"optics", "mc", "--albedo", "0.9", "--g", "-nan"}, 2, {"--g", "NaN"}},
      {{"optics", "mc", "--albedo", "0.9", "--r-bins", "-3"}, 1, {"--r-bins", "must be >= 0"}},
      {{"optics", "mc", "--albedo", "0.9", "--optical-thickness", "nan"}, 1, {"--optical-thickness", "NaN"}},
      {{"optics", "rho", "--albedo", "0.9", "--optical-thickness", "1e400"},
       1,
       {"--optical-thickness", "range"}},
      {{"optics", "profile", "--albedo", "0.9", "--sigma-t-per-mm", "1e308", "--r-mm", "1"},
       1,
       {"sigma_t_per_mm"}},
      {{"optics", "profile", "--albedo", "0.9", "--sigma-t-per-mm", "1", "--r-mm", "1,nan"},
       1,
       {"--r-mm", "NaN"}},
      {{"optics", "profile", "--albedo", "0.9", "--sigma-t-per-mm", "1", "--r-mm", "1,,2"}, 1, {"--r-mm"}},
  };
  for (const auto& c : cases) expect_case(c);
  EXPECT_FALSE(std::filesystem::exists(at("v"))) << "a refused validation made its folder";
}

// NaN passed CLI11's PositiveNumber; a weight of inf reached the fitter.
TEST_F(BadNumbers, FitAndRecipeWeights) {
  const std::vector<Case> cases = {
      {{"fit", "material", "--measurement", at("m.json"), "--rho-weight", "nan"}, 2, {"--rho-weight", "NaN"}},
      {{"fit", "pigments", "--database", at("db.json"), "--out", at("p.json"), "--rho-weight", "NAN"},
       2,
       {"--rho-weight", "NaN"}},
      {{"recipe", "--pigments", at("p.json"), "--target", at("m.json"), "--rho-weight", "nan"},
       2,
       {"--rho-weight", "NaN"}},
      {{"bench", "validate", "--rho-weight", "nan", "--out", at("bv")}, 2, {"--rho-weight", "NaN"}},
      {{"recipe", "--pigments", at("p.json")}, 2, {"--target"}},
      {{"recipe", "predict", "--pigments", at("p.json"), "--recipe", at("recipe.json"), "--r-max-mm", "nan"},
       2,
       {"--r-max-mm", "NaN"}},
  };
  for (const auto& c : cases) expect_case(c);
}

TEST_F(BadNumbers, DilutionWeights) {
  const std::vector<Case> cases = {
      // 1e308 g: the mix weight overflowed to inf and the choice of dilution level never ended.
      {{"dilution", "--recipes", at("recipe.json"), "--sample-g", "1e308"}, 1, {"sample_g", "100000 g"}},
      {{"dilution", "--recipes", at("recipe.json"), "--sample-g", "1e6"}, 1, {"sample_g", "100000 g"}},
      {{"dilution", "--recipes", at("recipe.json"), "--sample-g", "nan"}, 2, {"--sample-g", "NaN"}},
      {{"dilution", "--recipes", at("recipe.json"), "--sample-g", "inf"}, 1, {"sample_g"}},
      {{"dilution", "--recipes", at("recipe.json"), "--min-weighing-g", "1e300"}, 1, {"min_weighing_g"}},
      {{"dilution", "--recipes", at("recipe.json"), "--balance-g", "nan"}, 2, {"--balance-g", "NaN"}},
  };
  for (const auto& c : cases) expect_case(c);
}

TEST_F(BadNumbers, BenchSynthesis) {
  const std::vector<Case> cases = {
      // 0.7 + 0.7 of pigment left the base at -0.4.
      {{"bench", "synth", "--concentrations", at("over_one.json"), "--out", at("s.json"), "--photons",
        "1000"},
       1,
       {"sum of the pigment concentrations", "at most 1"}},
      // ceil(1e300 / 0.1) overflowed an int: the message said r_max_mm = -214748364.8.
      {{"bench", "synth", "--concentrations", at("one_white.json"), "--out", at("s.json"), "--r-max-mm",
        "1e300"},
       1,
       {"r_max_mm = 1e+300", "100000 profile bins"}},
      {{"bench", "synth", "--concentrations", at("one_white.json"), "--out", at("s.json"), "--photons", "-1"},
       2,
       {"--photons", "negative"}},
      {{"bench", "synth", "--concentrations", at("one_white.json"), "--out", at("s.json"), "--photons",
        "1e11"},
       2,
       {"--photons", "not a whole number"}},
      {{"bench", "synth", "--concentrations", at("one_white.json"), "--out", at("s.json"), "--photons",
        "20000000000"},
       1,
       {"photons", "1e10"}},
      // The missing folder was found only after the whole database had been synthesised and written.
      {{"bench", "database", "--out", at("db.json"), "--targets", "2"}, 2, {"--targets-dir"}},
  };
  for (const auto& c : cases) expect_case(c);
  EXPECT_FALSE(std::filesystem::exists(at("s.json")));
  EXPECT_FALSE(std::filesystem::exists(at("db.json")));
}

TEST_F(BadNumbers, MeasureOptions) {
  const std::string out = at("m.json");
  const std::vector<Case> cases = {
      // "1,2,3" was read as 1,2.
      {{"measure", "--virtual", "--sample", at("sample.json"), "--thickness-mm", "20", "--out", out,
        "--fit-range", "1,2,3"},
       1,
       {"--fit-range", "expected 2", "got 3"}},
      {{"measure", "--virtual", "--sample", at("sample.json"), "--thickness-mm", "20", "--out", out,
        "--fit-range", "1,nan"},
       1,
       {"--fit-range", "NaN"}},
      {{"measure", "--virtual", "--sample", at("sample.json"), "--thickness-mm", "20", "--out", out,
        "--fit-range", "3,1"},
       1,
       {"--fit-range", "R0 < R1"}},
      // Missing required options are usage errors (docs/conventions.md: exit 2).
      {{"measure", "--out", out}, 2, {"--thickness-mm"}},
      {{"measure", "--thickness-mm", "20", "--out", out}, 2, {"--session", "--calibration"}},
      {{"measure", "--virtual", "--thickness-mm", "20", "--out", out}, 2, {"--sample"}},
      {{"measure", "--virtual", "--sample", at("sample.json"), "--thickness-mm", "nan", "--out", out},
       1,
       {"--thickness-mm"}},
      {{"measure", "--virtual", "--sample", at("sample.json"), "--thickness-mm", "20", "--out", out,
        "--drift", "nan"},
       2,
       {"--drift", "NaN"}},
      // mc_photons of 1e15 had no upper bound (and -5 or 1e30 were cast to uint64 unchecked).
      {{"measure", "--virtual", "--sample", at("sample_1e15.json"), "--thickness-mm", "20", "--out", out},
       1,
       {"mc_photons", "1e10"}},
  };
  for (const auto& c : cases) expect_case(c);
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(BadNumbers, LensOptions) {
  // Any existing file passes the options' ExistingFile checks; the value check comes first.
  const std::string some_file = at("a_file");
  const std::vector<Case> cases = {
      // --width -1 was taken for "not given".
      {{"lens", "simulate", "--lens", some_file, "--source", some_file, "--out", at("v.png"), "--width",
        "-1"},
       2,
       {"--width", "-1"}},
      {{"lens", "simulate", "--lens", some_file, "--source", some_file, "--out", at("v.png"), "--height",
        "0"},
       2,
       {"--height"}},
      {{"lens", "simulate", "--lens", some_file, "--source", some_file, "--out", at("v.png"), "--pupil-mm",
        "nan"},
       2,
       {"--pupil-mm", "NaN"}},
      {{"lens", "example", "--out", at("ex"), "--size", "100000"}, 1, {"--size", "8192"}},
      {{"lens", "example", "--out", at("ex"), "--size", "-8"}, 1, {"--size"}},
  };
  for (const auto& c : cases) expect_case(c);
  EXPECT_FALSE(std::filesystem::exists(at("ex")));
}

// Steps below the machine's coordinate step: --stepover-mm 1e-9 and a 1e-9 mm roughing tool
// overflowed an int in the line placement and crashed (SIGSEGV); 1e-5 and a 1e-9 step-down ran
// for minutes.
TEST_F(BadNumbers, CamSteps) {
  // cam plan on a 10 mm flat, with --stock-mm 20,20,5 and --tool ball:1 unless the case gives its own.
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = {"cam", "plan", "--heightmap", at("flat.exr"), "--out", at("t.nc")};
    for (const std::string o : {"--stock-mm", "--tool"})
      if (std::find(extra.begin(), extra.end(), o) == extra.end()) {
        a.push_back(o);
        a.push_back(o == "--tool" ? "ball:1" : "20,20,5");
      }
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const std::vector<Case> cases = {
      {with({"--stepover-mm", "1e-9"}), 1, {"stepover_mm = 1e-09", "coordinate step of 0.01 mm"}},
      {with({"--stepover-mm", "1e-5"}), 1, {"stepover_mm = 1e-05", "coordinate step"}},
      {with({"--format", "gcode", "--machine", "generic-gcode", "--stepover-mm", "1e-5"}),
       1,
       {"stepover_mm", "generic-gcode's coordinate step of 0.001 mm"}},
      {with({"--rough-tool", "flat:1e-9"}), 1, {"rough_stepover_mm", "flat:1e-09", "coordinate step"}},
      {with({"--rough-tool", "flat:3", "--stepdown-mm", "1e-9"}),
       1,
       {"stepdown_mm = 1e-09", "coordinate step"}},
      // Layers x rows x points past the limit (a 0.03 mm end mill, 0.1 mm layers through 30 mm).
      {with({"--rough-tool", "flat:0.03", "--stepdown-mm", "0.1", "--stock-mm", "20,20,30"}),
       1,
       {"stepdown_mm = 0.1", "toolpoints", "limit"}},
      {with({"--stepover-mm", "nan"}), 2, {"--stepover-mm", "NaN"}},
      {with({"--stock-mm", "20,nan,5"}), 1, {"--stock-mm", "NaN"}},
      {with({"--stock-mm", "20,20"}), 1, {"--stock-mm", "expected 3", "got 2"}},
      // Values the user never typed: std::to_string(1e308) has 309 digits, the enum printed as 0.
      {with({"--tool", "flat:1e308"}), 1, {"diameter_mm = 1e+308", "at most 100 mm"}},
      {with({"--rough-tool", "vbit:30:0.1"}), 1, {"rough tool 'vbit:30:0.1:3.175'", "flat end mill"}},
      {{"cam", "plan", "--stock-mm", "20,20,5", "--out", at("t.nc")}, 2, {"--lens", "--stl", "--heightmap"}},
      {{"cam", "verify", "--toolpath", at("t.nc"), "--tool", "ball:1", "--against", at("flat.exr"),
        "--gouge-tol-mm", "nan"},
       2,
       {"--gouge-tol-mm", "NaN"}},
      {{"cam", "crop", "--from", at("flat.exr"), "--window-mm", "0,0,nan,5", "--out", at("c.exr")},
       2,
       {"--window-mm", "NaN"}},
  };
  for (const auto& c : cases) expect_case(c);
  EXPECT_FALSE(std::filesystem::exists(at("t.nc")));
}

// A reflectance of 1.99 in every band is above anything a material reflects (rho <= 1.08 at
// eta 1.41, eq. 3.2): it once reached Ceres (whose glog output came before appfab's message), then
// gave a 5 % white recipe with exit 0. It is one line naming the target and the band.
TEST_F(BadNumbers, TargetsAboveTheRhoTableAreOneMessage) {
  const CommandResult r = run_command(
      {appfab(), "recipe", "--pigments", at("pigments.json"), "--target", at("target_rho199.json")});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(
      r.err.rfind("appfab: error: target '" + at("target_rho199.json") + "' band 465 nm: rho = 1.99 is above",
                  0),
      0u)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.find("InitGoogleLogging"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "") << r.out;
}

// Ceres logs through glog: 30 lines of residual dumps came before appfab's one-line message.
TEST_F(BadNumbers, CeresFailuresAreOneMessage) {
  const CommandResult r = run_command(
      {appfab(), "recipe", "--pigments", at("pigments.json"), "--target", at("target_ceres_fails.json")});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.rfind("appfab: error: mixture optimisation: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.find("InitGoogleLogging"), std::string::npos) << r.err;
}

// An --out the file system refuses: an uncaught std::filesystem error was printed as an internal
// error. Each names the option and the reason.
TEST_F(BadNumbers, OutputFoldersTheSystemRefuses) {
  const std::vector<Case> cases = {
      {{"lens", "example", "--out", "/proc/appfab_no_such/x"},
       1,
       {"--out", "/proc/appfab_no_such/x", "cannot create"}},
      {{"lens", "example", "--out", at("a_file") + "/x"}, 1, {"--out", "cannot create", "Not a directory"}},
      {{"measure", "--virtual", "--sample", at("sample.json"), "--thickness-mm", "20", "--out",
        at("a_file") + "/m.json"},
       1,
       {"--out", "cannot create"}},
      {{"optics", "validate", "--photons", "1000", "--out", at("a_file") + "/v"},
       1,
       {"--out", "cannot create"}},
  };
  for (const auto& c : cases) expect_case(c);
}

}  // namespace
}  // namespace appfab::testing
