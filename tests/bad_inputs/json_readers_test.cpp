// Bad inputs, per JSON reader: every reader of an appfab JSON file refuses what is not a regular
// file, files over the JSON size cap, nesting deeper than kMaxJsonDepth, empty and malformed text,
// other documents, other formats and newer versions — each with appfab::Error of the stated code
// and a message naming the file and the field or limit (docs/conventions.md, "Input limits").
// One table of hostile files (kCases) runs against one table of readers (readers()).
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "appfab/calibration/calibration.h"
#include "appfab/calibration/virtual_instrument.h"
#include "appfab/cam/machine.h"
#include "appfab/cam/surface.h"
#include "appfab/cam/tool.h"
#include "appfab/camera/device_geometry.h"
#include "appfab/capture/session.h"
#include "appfab/core/error.h"
#include "appfab/device/program_json.h"
#include "appfab/fit/pigments.h"
#include "appfab/io/input_limits.h"
#include "appfab/io/measurement.h"
#include "appfab/lens/design.h"
#include "appfab/optics/rho_table.h"
#include "appfab/recipe/recipe.h"
#include "temp_dir.h"

namespace appfab {
namespace {

namespace fs = std::filesystem;

struct Reader {
  std::string name;
  std::string format;     // its "format" string
  std::string file_name;  // what the reader opens inside the test folder
  std::function<void(const std::string& path)> read;
};

void PrintTo(const Reader& r, std::ostream* os) { *os << r.name; }

std::vector<Reader> readers() {
  const auto parent = [](const std::string& p) { return fs::path(p).parent_path().string(); };
  return {
      {"measurement", "appfab.measurement", "m.json", [](const std::string& p) { read_measurement(p); }},
      {"database", "appfab.database", "db.json", [](const std::string& p) { read_database(p); }},
      {"calibration", "appfab.calibration", "cal.json",
       [](const std::string& p) { calibration::read_calibration(p); }},
      {"capture_session", "appfab.session", "session.json",
       [parent](const std::string& p) { capture::Session::open(parent(p)); }},
      {"capture_plan", "appfab.capture_plan", "plan.json",
       [](const std::string& p) { capture::read_plan(p); }},
      {"program", "appfab.program", "program.json", [](const std::string& p) { device::load_program(p); }},
      {"pigments", "appfab.pigments", "pigments.json", [](const std::string& p) { fit::read_pigments(p); }},
      {"recipe", "appfab.recipe", "recipe.json", [](const std::string& p) { recipe::read_recipe(p); }},
      {"machine_profile", "appfab.cam_machine", "machine.json",
       [](const std::string& p) { cam::load_machine_file(p); }},
      {"lens_json", "appfab.lens", "lens.json", [](const std::string& p) { lens::read_lens_json(p); }},
      {"cam_lens_json", "appfab.lens", "lens.json", [](const std::string& p) { cam::load_surface(p); }},
      {"device_geometry", "appfab.device_geometry", "geometry.json",
       [](const std::string& p) { camera::load_device_geometry(p); }},
      {"virtual_sample", "appfab.virtual_sample", "sample.json",
       [](const std::string& p) { calibration::read_virtual_sample(p); }},
      {"rho_table", "appfab.rho_table", "rho.json", [](const std::string& p) { optics::RhoTable::load(p); }},
      // The tool defaults behind every tool spec: <data>/cam/tools.json.
      {"tool_defaults", "appfab.cam_tools", "data/cam/tools.json",
       [](const std::string& p) {
         const std::string data = fs::path(p).parent_path().parent_path().string();
         ::setenv("APPFAB_DATA_DIR", data.c_str(), 1);
         struct Unset {
           ~Unset() { ::unsetenv("APPFAB_DATA_DIR"); }
         } unset;
         cam::parse_tool("flat:3");
       }},
  };
}

std::string nested(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

struct Case {
  std::string name;
  // Makes the hostile input at `path` for a reader of `format`.
  std::function<void(const std::string& path, const std::string& format)> make;
  ErrorCode code;
  std::vector<std::string> in_message;  // besides the path, which every message names
};

const std::vector<Case> kCases = {
    {"directory",
     [](const std::string& p, const std::string&) { fs::create_directories(p); },
     ErrorCode::kIo,
     {"is a directory"}},
    {"dev_zero",
     [](const std::string& p, const std::string&) { fs::create_symlink("/dev/zero", p); },
     ErrorCode::kIo,
     {"not a regular file"}},
    {"fifo",
     [](const std::string& p, const std::string&) { ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0); },
     ErrorCode::kIo,
     {"not a regular file"}},
    {"over_the_json_cap",
     [](const std::string& p, const std::string&) {
       write(p, "{}");
       fs::resize_file(p, kMaxJsonFileBytes + 1);  // sparse: no disk used
     },
     ErrorCode::kFormat,
     {"128.0 MiB", "larger than"}},
    {"empty",
     [](const std::string& p, const std::string&) { write(p, "  \n"); },
     ErrorCode::kFormat,
     {"empty file"}},
    {"not_json",
     [](const std::string& p, const std::string&) { write(p, "{\"format\": "); },
     ErrorCode::kFormat,
     {"not valid JSON", "line 1"}},
    {"provenance_nested_100000_deep",
     [](const std::string& p, const std::string& f) {
       write(p, "{\"format\": \"" + f + "\", \"version\": 1, \"provenance\": " + nested(100000) + "}");
     },
     ErrorCode::kFormat,
     {"nests deeper than the limit of 64"}},
    {"nested_one_past_the_limit",
     [](const std::string& p, const std::string& f) {
       write(p, "{\"format\": \"" + f + "\", \"version\": 1, \"x\": " + nested(kMaxJsonDepth) + "}");
     },
     ErrorCode::kFormat,
     {"nests deeper than the limit of 64"}},
    {"array_document",
     [](const std::string& p, const std::string&) { write(p, "[1, 2]"); },
     ErrorCode::kFormat,
     {}},
    {"other_format",
     [](const std::string& p, const std::string&) {
       write(p, R"({"format": "appfab.other", "version": 1})");
     },
     ErrorCode::kFormat,
     {"format"}},
    {"format_is_a_number",
     [](const std::string& p, const std::string&) { write(p, R"({"format": 7, "version": 1})"); },
     ErrorCode::kFormat,
     {"format"}},
    {"newer_version",
     [](const std::string& p, const std::string& f) {
       write(p, "{\"format\": \"" + f + "\", \"version\": 99}");
     },
     ErrorCode::kFormat,
     {"version"}},
};

struct Param {
  Reader reader;
  Case bad;
};

void PrintTo(const Param& p, std::ostream* os) { *os << p.reader.name << " / " << p.bad.name; }

class JsonReaderBadInput : public ::testing::TestWithParam<Param> {};

TEST_P(JsonReaderBadInput, FailsWithTheCodeAndNamesTheFile) {
  const Param& prm = GetParam();
  // The folder is named after the reader only: the messages are searched for words like "format".
  testing::TempDir dir("appfab_bad_json_" + prm.reader.name);
  const std::string path = dir / prm.reader.file_name;
  fs::create_directories(fs::path(path).parent_path());
  prm.bad.make(path, prm.reader.format);
  try {
    prm.reader.read(path);
    FAIL() << prm.reader.name << " accepted " << prm.bad.name;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(error_code_name(e.code()), error_code_name(prm.bad.code)) << msg;
    EXPECT_NE(msg.find(path), std::string::npos) << "the message does not name the file: " << msg;
    for (const auto& part : prm.bad.in_message) EXPECT_NE(msg.find(part), std::string::npos) << msg;
    EXPECT_EQ(msg.find("[json.exception"), std::string::npos) << "a raw library message: " << msg;
  } catch (const std::exception& e) {
    FAIL() << "not an appfab::Error: " << e.what();
  }
}

std::vector<Param> all_params() {
  std::vector<Param> out;
  for (const auto& r : readers())
    for (const auto& c : kCases) out.push_back({r, c});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Readers, JsonReaderBadInput, ::testing::ValuesIn(all_params()),
                         [](const ::testing::TestParamInfo<Param>& i) {
                           return i.param.reader.name + "_" + i.param.bad.name;
                         });

// The header check reads the same in every reader (appfab/io/json_fields.h, check_header).
class JsonReaderHeader : public ::testing::TestWithParam<Reader> {};

TEST_P(JsonReaderHeader, OtherFormatsAndNewerVersionsReadTheSameEverywhere) {
  const Reader& r = GetParam();
  testing::TempDir dir("appfab_json_header_" + r.name);
  const std::string path = dir / r.file_name;
  fs::create_directories(fs::path(path).parent_path());
  const auto message = [&] {
    try {
      r.read(path);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  write(path, R"({"format": "appfab.other", "version": 1})");
  EXPECT_EQ(message(), "'" + path + "': format: 'appfab.other' is not '" + r.format + "'");
  write(path, "{\"format\": \"" + r.format + "\", \"version\": 99}");
  EXPECT_EQ(message().rfind("'" + path + "': version: 99 is newer than this build reads (", 0), 0u)
      << message();
  write(path, "{\"format\": \"" + r.format + "\"}");
  EXPECT_EQ(message(), "'" + path + "': version: missing field");
}

INSTANTIATE_TEST_SUITE_P(Readers, JsonReaderHeader, ::testing::ValuesIn(readers()),
                         [](const ::testing::TestParamInfo<Reader>& i) { return i.param.name; });

// Nesting at the limit is no depth error: the reader goes on and judges the content.
class JsonReaderAtTheDepthLimit : public ::testing::TestWithParam<Reader> {};

TEST_P(JsonReaderAtTheDepthLimit, IsNotADepthError) {
  const Reader& r = GetParam();
  testing::TempDir dir("appfab_json_at_limit_" + r.name);
  const std::string path = dir / r.file_name;
  fs::create_directories(fs::path(path).parent_path());
  write(path, "{\"format\": \"" + r.format + "\", \"version\": 1, \"x\": " + nested(kMaxJsonDepth - 1) + "}");
  std::string msg = "(accepted)";
  try {
    r.read(path);
  } catch (const Error& e) {
    msg = e.what();
  }
  EXPECT_EQ(msg.find("nests deeper"), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(Readers, JsonReaderAtTheDepthLimit, ::testing::ValuesIn(readers()),
                         [](const ::testing::TestParamInfo<Reader>& i) { return i.param.name; });

}  // namespace
}  // namespace appfab
