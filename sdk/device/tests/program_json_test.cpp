// Programs as JSON: round trip, every structural fault and device-rule violation named by field.
#include "appfab/device/program_json.h"

#include <gtest/gtest.h>

#include "appfab/core/error.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab::device {
namespace {

using nlohmann::json;

json example() {
  return json::parse(R"({
    "format": "appfab.program", "version": 1, "id": 17, "lead_in_us": 1000, "step_gap_us": 20000,
    "steps": [
      {"set": "reflectance", "channel": 0, "level": 2048, "warmup_us": 20000, "gap_us": 500,
       "exposures_us": [1000, 4000, 16000], "band_nm": 450},
      {"set": "profile", "channel": 4, "level": 4095, "warmup_us": 5000,
       "exposures_us": [250], "trigger": "frame_window"}
    ]})");
}

std::string error_of(const json& doc, ErrorCode* code = nullptr) {
  try {
    program_from_json(doc, "p.json");
  } catch (const Error& e) {
    if (code) *code = e.code();
    return e.what();
  }
  return "";
}

TEST(ProgramJson, ReadsTheSchema) {
  const fw::Program p = program_from_json(example(), "p.json");
  EXPECT_EQ(p.id, 17u);
  EXPECT_EQ(p.n_steps, 2);
  EXPECT_EQ(p.steps[0].exposure_us[2], 16000u);
  EXPECT_EQ(p.steps[1].set, 1);
  EXPECT_EQ(p.steps[1].trigger_mode, static_cast<uint8_t>(fw::TriggerMode::kFrameWindow));
  EXPECT_EQ(p.steps[1].gap_us, 0u);
  const fw::Program q = program_from_json(program_to_json(p), "round-trip");
  EXPECT_EQ(fw::program_hash(q), fw::program_hash(p));
}

TEST(ProgramJson, DeviceRuleViolationsNameTheField) {
  struct Case {
    const char* pointer;
    json value;
    const char* message;
  } cases[] = {
      {"/steps/1/channel", 7, "'p.json': steps[1].channel = 7: unknown_channel"},
      {"/steps/0/set", 3, "'p.json': steps[0].set = 3: unknown_set"},
      {"/steps/0/set", "side", "steps[0].set = \"side\": unknown_set"},
      {"/steps/0/exposures_us/1", 5, "'p.json': steps[0].exposures_us[1] = 5: exposure_out_of_range"},
      {"/steps/0/level", 5000, "'p.json': steps[0].level = 5000: level_out_of_range"},
      {"/steps/1/trigger", "soft", "steps[1].trigger = \"soft\": bad_trigger_mode"},
      {"/steps/0/warmup_us", 30000000, "'p.json': steps[0].warmup_us = 30000000: warmup_out_of_range"},
      {"/steps/1/exposures_us", json::array(), "'p.json': steps[1].exposures_us: empty: no_exposures"},
      {"/steps/1/exposures_us", json(std::vector<int>(9, 100)),
       "steps[1].exposures_us: 9 exposures (at most 8)"},
      {"/steps", json::array(), "'p.json': steps: empty: empty_program"},
  };
  for (const auto& c : cases) {
    json doc = example();
    doc[json::json_pointer(c.pointer)] = c.value;
    ErrorCode code{};
    const std::string msg = error_of(doc, &code);
    EXPECT_NE(msg.find(c.message), std::string::npos) << c.pointer << ": " << msg;
    EXPECT_EQ(code, ErrorCode::kInvalidArgument) << c.pointer;
  }
  json many = example();
  for (int i = 0; i < 40; ++i) many["steps"].push_back(many["steps"][0]);
  EXPECT_NE(error_of(many).find("42 steps (at most 32): too_many_steps"), std::string::npos);
}

TEST(ProgramJson, StructuralFaultsAreFormatErrors) {
  struct Case {
    const char* pointer;
    json value;
    const char* message;
  } cases[] = {
      {"/format", "appfab.recipe", "'p.json': format: 'appfab.recipe' is not 'appfab.program'"},
      {"/version", 2, "'p.json': version: 2 is newer than this build reads (1); update appfab"},
      {"/steps/0/channel", "one", "'p.json': steps[0].channel: must be an integer, got string \"one\""},
      {"/steps/0/level", -1, "'p.json': steps[0].level: -1: must be in [0, 65535]"},
      {"/steps/0/exposures_us/2", 1e10, "'p.json': steps[0].exposures_us[2]: must be an integer"},
      {"/steps/0/colour", "red", "'p.json': steps[0].colour: unknown field"},
      {"/steps/0/exposures_us", 5, "'p.json': steps[0].exposures_us: must be an array"},
      // A number where the trigger's name belongs (found by fuzz_program): a format error naming
      // the field, never the JSON library's own type error.
      {"/steps/0/trigger", 2, "'p.json': steps[0].trigger: must be a string, got number 2"},
  };
  for (const auto& c : cases) {
    json doc = example();
    doc[json::json_pointer(c.pointer)] = c.value;
    ErrorCode code{};
    const std::string msg = error_of(doc, &code);
    EXPECT_NE(msg.find(c.message), std::string::npos) << c.pointer << ": " << msg;
    EXPECT_EQ(code, ErrorCode::kFormat) << c.pointer;
  }
  json no_id = example();
  no_id.erase("id");
  EXPECT_EQ(error_of(no_id), "'p.json': id: missing field");
}

// The reader's messages name the file and the field (appfab/io/json_fields.h). A program holds
// integers only: NaN (written as null) is not an integer.
TEST(ProgramJson, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const appfab::testing::TempDir dir("program_reader");
  appfab::testing::ReaderCase c{dir / "program.json", example(), "appfab.program", 1, "/steps/1/level", ""};
  c.not_finite = "/steps/0/exposures_us/1";
  c.nan_why = "must be an integer, got null";
  appfab::testing::expect_reader_errors(c, [](const std::string& p) { load_program(p); });
}

TEST(ProgramJson, EdgeAndEventJsonKeys) {
  fw::Edge e{1234, static_cast<uint8_t>(fw::EdgeKind::kTriggerStart), 1, 3, 2, 1, 0};
  const json j = edge_to_json(e);
  EXPECT_EQ(j["kind"], "trigger_start");
  EXPECT_EQ(j["set"], "profile");
  EXPECT_EQ(j["tick"], 1234);
  fw::EventRecord r;
  r.trigger_start_tick = 10;
  r.led_off_tick = 99;
  r.flags = fw::kEventAborted;
  const json k = event_to_json(r);
  EXPECT_EQ(k["trigger_start_tick"], 10);
  EXPECT_EQ(k["led_off_tick"], 99);
  EXPECT_EQ(k["aborted"], true);
}

}  // namespace
}  // namespace appfab::device
