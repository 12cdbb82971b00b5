// The JSON field helpers every reader uses: each message reads "'<file>': <field.path>: <why>".
#include "appfab/io/json_fields.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "appfab/core/error.h"
#include "error_of.h"

namespace appfab {
namespace {

using appfab::testing::error_of;
using nlohmann::json;

const std::string kFile = "F.json";

TEST(JsonFields, CheckHeaderNamesTheFormatAndVersion) {
  EXPECT_EQ(check_header(json{{"format", "appfab.x"}, {"version", 2}}, kFile, "appfab.x", 3), 2);
  const auto e = [](const json& j) { return error_of([&] { check_header(j, kFile, "appfab.x", 1); }); };
  EXPECT_EQ(e(json::array()), "'F.json': document: must be an object, got array");
  EXPECT_EQ(e({{"version", 1}}), "'F.json': format: missing field");
  EXPECT_EQ(e({{"format", 7}, {"version", 1}}), "'F.json': format: must be a string, got number 7");
  EXPECT_EQ(e({{"format", "appfab.y"}, {"version", 1}}), "'F.json': format: 'appfab.y' is not 'appfab.x'");
  EXPECT_EQ(e({{"format", "appfab.x"}}), "'F.json': version: missing field");
  EXPECT_EQ(e({{"format", "appfab.x"}, {"version", 1.5}}),
            "'F.json': version: must be an integer, got number 1.5");
  EXPECT_EQ(e({{"format", "appfab.x"}, {"version", 0}}), "'F.json': version: 0 is not a valid version");
  EXPECT_EQ(e({{"format", "appfab.x"}, {"version", 2}}),
            "'F.json': version: 2 is newer than this build reads (1); update appfab");
  EXPECT_EQ(e({{"format", "appfab.x"}, {"version", 18446744073709551615ULL}}),
            "'F.json': version: 18446744073709551615 is newer than this build reads (1); update appfab");
  // Embedded in another document, the fields are named by their path.
  const json outer = {{"plan", {{"format", "appfab.y"}, {"version", 1}}}};
  EXPECT_EQ(error_of([&] { check_header(JsonField(outer, kFile)["plan"], "appfab.x", 1); }),
            "'F.json': plan.format: 'appfab.y' is not 'appfab.x'");
}

TEST(JsonFields, FieldsAreNamedByTheirPath) {
  const json j = json::parse(R"({"a": {"b": [1, 2.5, null, "x"], "n": -3, "s": "text", "t": true}})");
  const JsonField doc(j, kFile);
  const auto e = [](const std::function<void()>& f) { return error_of(f); };
  EXPECT_EQ(doc["a"]["b"][1].number(), 2.5);
  EXPECT_EQ(e([&] { doc["a"]["c"]; }), "'F.json': a.c: missing field");
  EXPECT_EQ(e([&] { doc["a"]["b"][2].number(); }),
            "'F.json': a.b[2]: must be a finite number, got null (NaN or infinity)");
  EXPECT_EQ(e([&] { doc["a"]["b"][3].number(); }), "'F.json': a.b[3]: must be a number, got string \"x\"");
  EXPECT_EQ(e([&] { doc["a"]["b"].numbers(); }),
            "'F.json': a.b[2]: must be a finite number, got null (NaN or infinity)");
  EXPECT_EQ(e([&] { doc["a"]["b"][4]; }), "'F.json': a.b: has 4 elements, needs at least 5");
  EXPECT_EQ(e([&] { doc["a"]["b"]["k"]; }), "'F.json': a.b: must be an object, got array");
  EXPECT_EQ(e([&] { doc["a"]["n"].size(); }), "'F.json': a.n: must be an array, got number -3");
  EXPECT_EQ(doc["a"]["n"].integer(-5, 5), -3);
  EXPECT_EQ(e([&] { doc["a"]["n"].integer(0, 4); }), "'F.json': a.n: -3: must be in [0, 4]");
  EXPECT_EQ(e([&] { doc["a"]["b"][1].int32(); }), "'F.json': a.b[1]: must be an integer, got number 2.5");
  EXPECT_EQ(e([&] { doc["a"]["s"].boolean(); }), "'F.json': a.s: must be true or false, got string \"text\"");
  EXPECT_EQ(e([&] { doc["a"]["t"].text(); }), "'F.json': a.t: must be a string, got boolean true");
  EXPECT_EQ(e([&] { doc["a"]["b"].numbers(2); }), "'F.json': a.b: must be an array of 2 numbers, got 4");
  EXPECT_TRUE(doc["a"]["t"].boolean());
  EXPECT_EQ(doc["a"].number_or("missing", 7.0), 7.0);
  EXPECT_EQ(doc["a"].text_or("s", "fallback"), "text");
  EXPECT_EQ(e([&] { doc["a"].number_or("s", 1.0); }), "'F.json': a.s: must be a number, got string \"text\"");
  // A document parsed from memory has no file name; the message is the field and the why.
  const std::string none;
  EXPECT_EQ(e([&] { JsonField(j, none)["z"]; }), "z: missing field");
  EXPECT_EQ(e([] { json_field_error("F.json", "", "empty file"); }), "'F.json': empty file");
}

TEST(JsonFields, ErrorsAreFormatErrors) {
  const json j = json::object();
  try {
    JsonField(j, kFile)["x"];
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFormat);
  }
}

}  // namespace
}  // namespace appfab
