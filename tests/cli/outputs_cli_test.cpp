// Outputs never destroy inputs, and results are complete or absent (host_tools/appfab/outputs.h).
//   OutputsCli.*: for every command that takes an input file and writes an output, the output named
//   as the input by another spelling, a hard link and a symlink is refused (exit 1, a message naming
//   both options) and the input is byte-identical afterwards; a distinct output is not refused.
//   Leftovers.*: a failed run leaves none of its outputs; a lens folder without its report.json (an
//   interrupted `lens design`) is refused downstream; stale temporaries of dead runs are removed.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {

namespace fs = std::filesystem;

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void put(const std::string& p, const std::string& text) {
  fs::create_directories(fs::path(p).parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// One command: `args` with "{in}" (the input, a file named `input` in the work folder), "{out}"
// (the output under test) and "{dir}" (the work folder); `in_option` and `out_option` name them.
// folder_output: the output is a folder, and "{out}" is the folder that holds the input.
struct Row {
  std::string name, input, in_option, out_option;
  std::vector<std::string> args;
  bool folder_output = false;
};

const std::vector<Row>& rows() {
  static const std::vector<Row> r = {
      {"cam verify --png",
       "job.nc",
       "--toolpath",
       "--png",
       {"cam", "verify", "--toolpath", "{in}", "--tool", "flat:1", "--against", "{dir}/d.exr", "--png",
        "{out}"}},
      {"cam plan --out",
       "h.exr",
       "--heightmap",
       "--out",
       {"cam", "plan", "--heightmap", "{in}", "--stock-mm", "10,10,5", "--out", "{out}"}},
      {"cam crop --out",
       "h.exr",
       "--from",
       "--out",
       {"cam", "crop", "--from", "{in}", "--window-mm", "0,0,1,1", "--out", "{out}"}},
      {"recipe --out",
       "target.json",
       "--target",
       "--out",
       {"recipe", "--pigments", "{dir}/p.json", "--target", "{in}", "--out", "{out}"}},
      {"recipe predict --out",
       "recipe.json",
       "--recipe",
       "--out",
       {"recipe", "predict", "--pigments", "{dir}/p.json", "--recipe", "{in}", "--out", "{out}"}},
      {"dilution --out",
       "recipe.json",
       "--recipes",
       "--out",
       {"dilution", "--recipes", "{in}", "--out", "{out}"}},
      {"dilution --text-out",
       "recipe.json",
       "--recipes",
       "--text-out",
       {"dilution", "--recipes", "{in}", "--text-out", "{out}"}},
      {"fit pigments --out",
       "db.json",
       "--database",
       "--out",
       {"fit", "pigments", "--database", "{in}", "--out", "{out}"}},
      {"lens simulate --out",
       "S.png",
       "--source",
       "--out",
       {"lens", "simulate", "--lens", "{dir}/lens.json", "--source", "{in}", "--out", "{out}"}},
      {"device run --events",
       "P.json",
       "--program",
       "--events",
       {"device", "run", "--program", "{in}", "--events", "{out}"}},
      {"device dry-run --plot",
       "P.json",
       "--program",
       "--plot",
       {"device", "dry-run", "--program", "{in}", "--plot", "{out}"}},
      {"bench synth --out",
       "c.json",
       "--concentrations",
       "--out",
       {"bench", "synth", "--concentrations", "{in}", "--out", "{out}"}},
      {"bench database --out",
       "p.json",
       "--pigments",
       "--out",
       {"bench", "database", "--pigments", "{in}", "--out", "{out}"}},
      {"measure --virtual --out",
       "sample.json",
       "--sample",
       "--out",
       {"measure", "--virtual", "--sample", "{in}", "--thickness-mm", "20", "--out", "{out}"}},
      {"measure --out onto the calibration",
       "cal.json",
       "--calibration",
       "--out",
       {"measure", "--session", "{dir}/s1", "--calibration", "{in}", "--thickness-mm", "20", "--out",
        "{out}"}},
      {"calibrate --out into the session",
       "gray/session.json",
       "--session",
       "--out",
       {"calibrate", "--session", "{dir}/gray", "--out", "{out}"}},
      {"capture --session",
       "P.json",
       "--program",
       "--session",
       {"capture", "--program", "{in}", "--session", "{out}"}},
      {"lens design --out",
       "imgs/S.png",
       "--source",
       "--out",
       {"lens", "design", "--source", "{in}", "--target", "{dir}/T.png", "--out", "{out}"},
       true},
  };
  return r;
}

std::vector<std::string> expand(const Row& row, const std::string& dir, const std::string& in,
                                const std::string& out) {
  std::vector<std::string> argv = {bin_path("appfab"), "-q"};
  for (std::string a : row.args) {
    for (const auto& [key, value] :
         {std::pair<std::string, std::string>{"{in}", in}, {"{out}", out}, {"{dir}", dir}})
      for (std::size_t p; (p = a.find(key)) != std::string::npos;) a.replace(p, key.size(), value);
    argv.push_back(a);
  }
  return argv;
}

// The work folder: the input and the other files the commands name (their content does not
// matter: the check runs before any command reads them).
void populate(const TempDir& dir, const Row& row) {
  for (const char* f : {"d.exr", "p.json", "lens.json", "T.png", "cal.json", "s1/session.json"})
    put(dir / f, "other file\n");
  put(dir / "gray/frames/x.png", "frame\n");
  put(dir / row.input, "the input: must stay as it is\n");
}

enum class Spelling { kOtherPath, kHardLink, kSymlink };

void expect_refused(const Row& row, Spelling how) {
  const TempDir dir("appfab_outputs_" + std::to_string(static_cast<int>(how)));
  populate(dir, row);
  const std::string in = dir / row.input, before = slurp(in);
  const fs::path in_path(in);
  std::string out;
  const fs::path target = row.folder_output ? in_path.parent_path() : in_path;
  switch (how) {
    case Spelling::kOtherPath:  // ./ and .. spellings of the same path
      out =
          (target.parent_path() / "." / ".." / target.parent_path().filename() / target.filename()).string();
      break;
    case Spelling::kHardLink:
      out = dir / "hardlink";
      fs::create_hard_link(target, out);
      break;
    case Spelling::kSymlink:
      out = dir / "symlink";
      fs::create_symlink(target, out);
      break;
  }
  const auto r = run_command(expand(row, dir.str(), in, out));
  const std::string what = row.name + " (" + out + ")";
  EXPECT_EQ(r.exit_code, 1) << what << "\n" << r.err;
  EXPECT_NE(r.err.find("may not replace an input"), std::string::npos) << what << "\n" << r.err;
  EXPECT_NE(r.err.find(row.in_option + " "), std::string::npos) << what << "\n" << r.err;
  EXPECT_NE(r.err.find(row.out_option + " "), std::string::npos) << what << "\n" << r.err;
  EXPECT_EQ(slurp(in), before) << what;
  EXPECT_TRUE(fs::exists(in)) << what;
}

TEST(OutputsCli, OutputByAnotherSpellingOfTheInputIsRefused) {
  for (const auto& row : rows()) expect_refused(row, Spelling::kOtherPath);
}

TEST(OutputsCli, OutputThatIsAHardLinkToTheInputIsRefused) {
  for (const auto& row : rows())
    if (!row.folder_output) expect_refused(row, Spelling::kHardLink);  // no hard links to folders
}

TEST(OutputsCli, OutputThatIsASymlinkToTheInputIsRefused) {
  for (const auto& row : rows()) expect_refused(row, Spelling::kSymlink);
}

TEST(OutputsCli, ADistinctOutputIsNotRefused) {
  // The same commands with an output beside the input: whatever else they say about these
  // placeholder files, they do not refuse the output.
  for (const auto& row : rows()) {
    const TempDir dir("appfab_outputs_distinct");
    populate(dir, row);
    const auto r = run_command(expand(row, dir.str(), dir / row.input, dir / "new_output"));
    EXPECT_EQ(r.err.find("may not replace an input"), std::string::npos) << row.name << "\n" << r.err;
  }
}

// ---- leftovers

TEST(Leftovers, FailedCamPlanLeavesNoSummary) {
  const TempDir dir("appfab_leftover_plan");
  auto r = run_command({bin_path("appfab"), "-q", "cam", "testsurface", "--kind", "mesa", "--size-mm", "4",
                        "--pixel-mm", "0.1", "--out", dir / "m.exr"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  fs::create_directories(dir / "job.rml");  // the toolpath cannot be written over a folder
  r = run_command({bin_path("appfab"), "-q", "cam", "plan", "--heightmap", dir / "m.exr", "--tool", "ball:1",
                   "--reach-tol-mm", "5", "--stock-mm", "10,10,5", "--out", dir / "job.rml"});
  EXPECT_NE(r.err.find("job.rml"), std::string::npos) << r.err;  // it failed writing, not planning
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "job.rml.json")) << "a summary for a toolpath that does not exist";
}

TEST(Leftovers, FailedDilutionLeavesNoPlan) {
  const TempDir dir("appfab_leftover_dilution");
  put(dir / "r.json",
      R"({"format": "appfab.recipe", "version": 1, "name": "t", "concentrations": {"white": 0.01},)"
      R"( "max_fraction": 0.05, "thickness_mm": 10.0})");
  const auto r = run_command({bin_path("appfab"), "dilution", "--recipes", dir / "r.json", "--out",
                              dir / "plan.json", "--text-out", dir / "missing/plan.txt"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_FALSE(fs::exists(dir / "plan.json")) << "the plan of a failed run";
}

TEST(Leftovers, FailedBenchDatabaseLeavesNoDatabase) {
  const TempDir dir("appfab_leftover_db");
  const auto r = run_command({bin_path("appfab"), "-q", "bench", "database", "--photons", "2000", "--out",
                              dir / "db.json", "--targets", "2"});  // --targets without --targets-dir
  EXPECT_EQ(r.exit_code, 2) << r.err;  // a missing option is a usage error (docs/conventions.md)
  EXPECT_NE(r.err.find("--targets-dir"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "db.json"));
}

TEST(Leftovers, FailedVirtualMeasureLeavesNoFolders) {
  const TempDir dir("appfab_leftover_measure");
  put(dir / "bad_sample.json", "{\"format\": \"appfab.virtual_sample\"}");
  auto r = run_command({bin_path("appfab"), "-q", "measure", "--virtual", "--sample", dir / "bad_sample.json",
                        "--thickness-mm", "20", "--out", dir / "new/m.json"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "new")) << "an empty output folder";
  r = run_command({bin_path("appfab"), "-q", "measure", "--virtual", "--sample",
                   std::string(APPFAB_TEST_DATA_DIR) + "/samples/virtual_silicone.json", "--thickness-mm",
                   "20", "--sim-speed", "-1", "--out", dir / "m.json"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "m.json.sessions")) << "the sessions folder of a failed run";
}

// A pid that is not running: a child that has exited and been reaped.
long dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST(Leftovers, LensFolderWithoutItsReportIsRefusedDownstream) {
  const TempDir dir("appfab_leftover_lens");
  // What an interrupted design used to leave: lens.json, no report.json.
  put(dir / "lens/lens.json", R"({"format": "appfab.lens", "version": 1})");
  put(dir / "S.png", "not read\n");
  const std::string appfab = bin_path("appfab");
  const std::vector<std::vector<std::string>> downstream = {
      {appfab, "cam", "plan", "--lens", dir / "lens", "--stock-mm", "30,30,10", "--out", dir / "l.rml"},
      {appfab, "cam", "crop", "--from", dir / "lens/lens.json", "--window-mm", "0,0,1,1", "--out",
       dir / "c.exr"},
      {appfab, "cam", "verify", "--toolpath", dir / "S.png", "--tool", "flat:1", "--against", dir / "lens"},
      {appfab, "lens", "simulate", "--lens", dir / "lens/lens.json", "--source", dir / "S.png", "--out",
       dir / "v.png"}};
  for (const auto& argv : downstream) {
    const auto r = run_command(argv);
    EXPECT_EQ(r.exit_code, 1) << argv[1] << " " << argv[2] << "\n" << r.err;
    EXPECT_NE(r.err.find("no report.json"), std::string::npos) << argv[1] << " " << argv[2] << "\n" << r.err;
  }
}

TEST(Leftovers, LensDesignBuildsItsFolderAsideAndCleansAfterKilledRuns) {
  const TempDir dir("appfab_leftover_design");
  const std::string appfab = bin_path("appfab");
  auto r = run_command({appfab, "lens", "example", "--out", dir / "ex", "--size", "128"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // A killed run's staging folder and a killed run's temporary file.
  const std::string stale = dir / ("d.tmp." + std::to_string(dead_pid()));
  put(stale + "/lens.json", "partial");
  // An earlier, interrupted result in place (lens.json, no report.json, leftovers).
  put(dir / "d/lens.json", "partial");
  put(dir / "d/lens.stl.unchecked", "partial");
  r = run_command({appfab, "-q", "lens", "design", "--source", dir / "ex/circles.png", "--target",
                   dir / "ex/panda.png", "--facets", "16", "--microfacets", "5", "--no-anneal", "--out",
                   dir / "d"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(stale)) << "the staging folder of a dead run";
  EXPECT_TRUE(fs::exists(dir / "d/report.json"));
  for (const auto& e : fs::directory_iterator(dir.path)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
    EXPECT_EQ(name.find(".old."), std::string::npos) << name;
  }
  for (const auto& e : fs::directory_iterator(dir / "d")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".unchecked"), std::string::npos) << name;
    EXPECT_EQ(name.find(".tmp."), std::string::npos) << name;
  }
  // A folder that is not a lens result is not replaced.
  put(dir / "mine/notes.txt", "keep me\n");
  r = run_command({appfab, "-q", "lens", "design", "--source", dir / "ex/circles.png", "--target",
                   dir / "ex/panda.png", "--facets", "16", "--microfacets", "5", "--no-anneal", "--out",
                   dir / "mine"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(slurp(dir / "mine/notes.txt"), "keep me\n");
}

}  // namespace
}  // namespace appfab::testing
