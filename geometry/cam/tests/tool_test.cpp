#include "appfab/cam/tool.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>

#include "appfab/cam/machine.h"
#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_file.h"
#include "error_of.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab::cam {
namespace {

TEST(Tool, ParsesVbitWithDefaultCuttingDiameterFromData) {
  const Tool t = parse_tool("vbit:30:0.1");
  EXPECT_EQ(t.kind, ToolKind::kVBit);
  EXPECT_DOUBLE_EQ(t.included_angle_deg, 30);
  EXPECT_DOUBLE_EQ(t.tip_flat_mm, 0.1);
  EXPECT_DOUBLE_EQ(t.diameter_mm, 3.175);  // data/cam/tools.json
  EXPECT_EQ(parse_tool("vbit:60:0.2:2").diameter_mm, 2.0);
}

TEST(Tool, ProfilesMatchTheClosedForms) {
  const Tool v = parse_tool("vbit:30:0.1:3");
  EXPECT_DOUBLE_EQ(v.profile_mm(0.0), 0.0);
  EXPECT_DOUBLE_EQ(v.profile_mm(0.05), 0.0);  // on the tip flat
  EXPECT_NEAR(v.profile_mm(1.0), 0.95 / std::tan(15 * std::numbers::pi / 180), 1e-12);
  const Tool b = parse_tool("ball:1.0");
  EXPECT_NEAR(b.profile_mm(0.3), 0.5 - 0.4, 1e-12);  // 3-4-5 triangle
  EXPECT_NEAR(b.profile_mm(0.5), 0.5, 1e-12);
  const Tool f = parse_tool("flat:3");
  EXPECT_EQ(f.profile_mm(1.4), 0.0);
  // A 90-degree V-bit without a flat rises 1:1.
  EXPECT_NEAR(parse_tool("vbit:90:0:4").profile_mm(1.7), 1.7, 1e-12);
}

TEST(Tool, ScallopHeightFormula) {
  // ball R = 1, step-over 1.2: cusp at 0.6 from both axes: 1 - sqrt(1 - 0.36) = 0.2.
  EXPECT_NEAR(parse_tool("ball:2").scallop_height_mm(1.2), 0.2, 1e-12);
  // V-bit 90 deg, tip 0.2, step 1.0: (1.0 - 0.2) / 2 / tan(45 deg) = 0.4.
  EXPECT_NEAR(parse_tool("vbit:90:0.2:4").scallop_height_mm(1.0), 0.4, 1e-12);
  // Step-over within the tip flat leaves no cusp.
  EXPECT_EQ(parse_tool("vbit:30:0.1:3").scallop_height_mm(0.08), 0.0);
  EXPECT_EQ(parse_tool("flat:3").scallop_height_mm(1.0), 0.0);
  EXPECT_THROW(parse_tool("ball:1").scallop_height_mm(1.5), Error);
}

TEST(Tool, RejectsBadSpecsByName) {
  for (const char* bad : {"", "drill:3", "ball", "ball:-1", "ball:x", "vbit:30", "vbit:190:0.1",
                          "vbit:30:5:3", "flat:0", "ball:1:2"}) {
    try {
      parse_tool(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument) << bad;
    }
  }
  try {
    parse_tool("vbit:200:0.1");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("included_angle_deg"), std::string::npos) << e.what();
  }
}

TEST(Machine, LoadsBothProfiles) {
  const Machine egx = load_machine("roland-egx600");
  EXPECT_EQ(egx.language, Language::kRml1);
  EXPECT_DOUBLE_EQ(egx.coordinate_step_mm, 0.01);
  EXPECT_GT(egx.z_travel_mm, 40.0);  // the spec's 4 cm lens limit fits
  EXPECT_FALSE(egx.unconfirmed.empty());
  const Machine g = load_machine("generic-gcode");
  EXPECT_EQ(g.language, Language::kGcode);
  EXPECT_LT(g.feed_xy_mm_per_s.min, g.feed_xy_mm_per_s.max);
}

// A profile whose fields have the wrong JSON type fails with appfab::Error naming the file and the
// field, never nlohmann's raw type_error.
TEST(Machine, WrongTypesNameTheFileAndField) {
  const auto dir = std::filesystem::temp_directory_path() / ("appfab_machine_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "m.json").string();
  const std::string good = read_file(data_path("cam/machines/roland-egx600.json"));
  struct Edit {
    const char* field;
    nlohmann::json value;
    const char* says;
  };
  for (const Edit& e :
       {Edit{"name", 42, "name: must be a string, got number 42"},
        Edit{"language", nlohmann::json::array(), "language: must be a string, got array"},
        Edit{"description", true, "description: must be a string, got boolean true"},
        Edit{"unconfirmed", nlohmann::json::array({1}), "unconfirmed[0]: must be a string, got number 1"},
        Edit{"version", "1", "version: must be an integer, got string \"1\""}}) {
    auto j = nlohmann::json::parse(good);
    j[e.field] = e.value;
    write_file_atomic(path, j.dump());
    try {
      load_machine_file(path);
      ADD_FAILURE() << e.field;
    } catch (const Error& err) {
      EXPECT_EQ(err.code(), ErrorCode::kFormat);
      EXPECT_NE(std::string(err.what()).find("'" + path + "': " + e.says), std::string::npos) << err.what();
    } catch (const std::exception& x) {
      ADD_FAILURE() << "raw library error for '" << e.field << "': " << x.what();
    }
  }
  std::filesystem::remove_all(dir);
}

// The readers' messages name the file and the field (appfab/io/json_fields.h).
TEST(Machine, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const appfab::testing::TempDir dir("machine_reader");
  const nlohmann::json good = read_json_file(data_path("cam/machines/roland-egx600.json"));
  appfab::testing::expect_reader_errors(
      {dir / "m.json", good, "appfab.cam_machine", 1, "/work_area_mm/y", "/feed_z_mm_per_s/max"},
      [](const std::string& p) { load_machine_file(p); });
  nlohmann::json j = good;
  j["coordinate_step_mm"] = -0.01;
  appfab::testing::write_json(dir / "m.json", j);
  EXPECT_EQ(appfab::testing::error_of([&] { load_machine_file(dir / "m.json"); }),
            "'" + (dir / "m.json") + "': coordinate_step_mm: -0.01: must be > 0");
}

// The tool defaults behind every tool spec (<data>/cam/tools.json), read from a data folder of the
// test's own through APPFAB_DATA_DIR.
TEST(Tool, DefaultsReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const appfab::testing::TempDir dir("tool_defaults_reader");
  std::filesystem::create_directories(dir.path / "cam");
  const nlohmann::json good = read_json_file(data_path("cam/tools.json"));
  ::setenv("APPFAB_DATA_DIR", dir.str().c_str(), 1);
  struct Unset {
    ~Unset() { ::unsetenv("APPFAB_DATA_DIR"); }
  } unset;
  appfab::testing::expect_reader_errors(
      {dir / "cam/tools.json", good, "appfab.cam_tools", 1, "/defaults/vbit/plunge_mm_per_s",
       "/defaults/vbit/cutting_diameter_mm"},
      [](const std::string&) { parse_tool("vbit:30:0.1"); });
}

TEST(Machine, UnknownNameListsTheKnownOnes) {
  try {
    load_machine("bridgeport");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNotFound);
    EXPECT_NE(std::string(e.what()).find("roland-egx600"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace appfab::cam
