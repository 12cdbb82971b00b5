// Input limits at the reader level (io/input_limits.h): what read_file, parse_json and the image
// decoders refuse, and that they refuse it before allocating or reading what the input declares.
#include "appfab/io/input_limits.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_file.h"
#include "error_of.h"
#include "temp_dir.h"

namespace appfab {
namespace {

using testing::error_of;
namespace fs = std::filesystem;

ErrorCode code_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.code();
  }
  ADD_FAILURE() << "no appfab::Error thrown";
  return ErrorCode::kInternal;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// --- read_file -------------------------------------------------------------------------------

TEST(ReadFile, RefusesADirectoryByName) {
  testing::TempDir dir("appfab_rf_dir");
  const std::string msg = error_of([&] { read_file(dir.str()); });
  EXPECT_TRUE(has(msg, "'" + dir.str() + "': is a directory")) << msg;
  EXPECT_EQ(code_of([&] { read_file(dir.str()); }), ErrorCode::kIo);
}

TEST(ReadFile, RefusesDevicesAndPipesBeforeReading) {
  testing::TempDir dir("appfab_rf_fifo");
  const std::string fifo = dir / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& p : {std::string("/dev/zero"), fifo}) {
    const std::string msg = error_of([&] { read_file(p); });  // neither reads forever nor blocks
    EXPECT_TRUE(has(msg, "'" + p + "': not a regular file")) << msg;
    EXPECT_EQ(code_of([&] { read_file(p); }), ErrorCode::kIo);
  }
}

TEST(ReadFile, CapsTheSizeFromStatAndWhileReading) {
  testing::TempDir dir("appfab_rf_cap");
  const std::string p = dir / "big";
  std::ofstream(p) << "0123456789";
  EXPECT_EQ(read_file(p, 10), "0123456789");
  const std::string msg = error_of([&] { read_file(p, 9); });
  EXPECT_TRUE(has(msg, "'" + p + "': 10 bytes is larger than the 9 bytes")) << msg;
  EXPECT_EQ(code_of([&] { read_file(p, 9); }), ErrorCode::kFormat);
  // /proc files report size 0: the cap holds while reading.
  EXPECT_FALSE(read_file("/proc/self/status").empty());
  EXPECT_TRUE(has(error_of([] { read_file("/proc/self/status", 16); }), "more than 16 bytes"));
}

TEST(ReadFile, SparseFileOverTheDefaultCapFailsAtOnce) {
  testing::TempDir dir("appfab_rf_sparse");
  const std::string p = dir / "huge.gcode";
  std::ofstream(p) << "G0";
  fs::resize_file(p, kMaxFileBytes + 1);
  EXPECT_TRUE(has(error_of([&] { read_file(p); }), "is larger than the 1.0 GiB"))
      << error_of([&] { read_file(p); });
}

// --- parse_json ------------------------------------------------------------------------------

TEST(ParseJson, CountsDepthOverTheTextNotInsideStrings) {
  const std::string deep = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  EXPECT_NO_THROW(parse_json(deep, "a.json"));
  const std::string msg = error_of([&] { parse_json("[" + deep + "]", "a.json"); });
  EXPECT_TRUE(has(msg, "'a.json': JSON nests deeper than the limit of 64")) << msg;
  // Brackets in strings (and escaped quotes) do not count.
  const std::string in_string = "{\"s\": \"\\\"" + std::string(1000, '[') + "\"}";
  EXPECT_NO_THROW(parse_json(in_string, "s.json"));
  // 10^6 deep fails quickly with the same message (nothing recursive runs).
  const std::string million = std::string(1000000, '{');
  EXPECT_TRUE(has(error_of([&] { parse_json(million, "m.json"); }), "nests deeper"));
}

TEST(ParseJson, MessagesNameTheFileWithoutTheLibraryPrefix) {
  const std::string msg = error_of([] { parse_json("{\"a\": tru}", "x.json"); });
  EXPECT_TRUE(has(msg, "'x.json': not valid JSON: parse error at line 1")) << msg;
  EXPECT_FALSE(has(msg, "[json.exception")) << msg;
  EXPECT_TRUE(has(error_of([] { parse_json("", "e.json"); }), "'e.json': empty file"));
}

TEST(CheckJsonFormat, NamesTheFieldAtFault) {
  using nlohmann::json;
  EXPECT_NO_THROW(
      check_json_format(json{{"format", "appfab.lens"}, {"version", 1}}, "l.json", "appfab.lens", 1));
  const auto msg = [](const json& j) {
    return error_of([&] { check_json_format(j, "l.json", "appfab.lens", 1); });
  };
  EXPECT_TRUE(has(msg(json::array()), "'l.json': document: must be an object, got array"));
  EXPECT_TRUE(has(msg(json{{"version", 1}}), "'l.json': format: missing field"));
  EXPECT_TRUE(
      has(msg(json{{"format", 3}, {"version", 1}}), "'l.json': format: must be a string, got number 3"));
  EXPECT_TRUE(has(msg(json{{"format", "appfab.lens"}}), "'l.json': version: missing field"));
  EXPECT_TRUE(has(msg(json{{"format", "appfab.lens"}, {"version", "1"}}),
                  "'l.json': version: must be an integer, got string \"1\""));
  EXPECT_TRUE(has(msg(json{{"format", "appfab.lens"}, {"version", 2}}),
                  "'l.json': version: 2 is newer than this build reads (1); update appfab"));
  EXPECT_TRUE(has(msg(json{{"format", "appfab.lens"}, {"version", 0}}),
                  "'l.json': version: 0 is not a valid version"));
}

TEST(JsonFileAccessors, TypedAccessNamesTheDottedField) {
  const nlohmann::json j = {{"name", 42}, {"setup", {{"ior", 1.5}}}};
  EXPECT_TRUE(has(error_of([&] { json_string(j, "name", "m.json"); }),
                  "'m.json': name: must be a string, got number 42"));
  EXPECT_TRUE(has(error_of([&] { json_member(j["setup"], "eta", "m.json", "setup"); }),
                  "'m.json': setup.eta: missing field"));
  EXPECT_EQ(json_string_or(j, "description", "none", "m.json"), "none");
}

// --- image sizes -----------------------------------------------------------------------------

TEST(ImageSize, LimitsSidesAndPixels) {
  EXPECT_NO_THROW(check_image_size("i", 8192, 8192));
  EXPECT_NO_THROW(check_image_size("i", kMaxImageSidePx, 2048));
  EXPECT_TRUE(has(error_of([] { check_image_size("'x.png'", 8193, 8192); }),
                  "'x.png': 8193 x 8192 pixels exceeds the limit of 67108864 pixels"));
  EXPECT_TRUE(has(error_of([] { check_image_size("i", kMaxImageSidePx + 1, 1); }), "a side exceeds"));
  EXPECT_TRUE(has(error_of([] { check_image_size("i", 0, 5); }), "empty"));
}

}  // namespace
}  // namespace appfab
