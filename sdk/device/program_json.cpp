// Programs as JSON (see appfab/device/program_json.h; schema in docs/formats.md).
#include "appfab/device/program_json.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"

namespace appfab::device {
namespace {

using nlohmann::json;

// An unsigned integer in [0, max], or `fallback` when the member is absent and a fallback is given.
std::uint64_t get_uint(const JsonField& obj, const char* key, std::uint64_t max,
                       std::optional<std::uint64_t> fallback = std::nullopt) {
  if (fallback && !obj.has(key)) return *fallback;
  return static_cast<std::uint64_t>(obj[key].integer(0, static_cast<std::int64_t>(max)));
}

const char* set_name(std::uint8_t s) { return s == 0 ? "reflectance" : s == 1 ? "profile" : "?"; }

}  // namespace

std::string describe_verdict(const fw::Program& p, const fw::Verdict& v) {
  const unsigned step = v.detail & 0xFF, exp = (v.detail >> 8) & 0xFF;
  const std::string st = "steps[" + std::to_string(step) + "]";
  const std::string name = fw::status_name(v.status);
  const fw::Step* s = step < fw::kMaxSteps ? &p.steps[step] : nullptr;
  switch (v.status) {
    case fw::Status::kOk: return "ok";
    case fw::Status::kEmptyProgram: return "steps: empty: " + name;
    case fw::Status::kTooManySteps:
      return "steps: " + std::to_string(v.detail) + " steps (at most " + std::to_string(fw::kMaxSteps) +
             "): " + name;
    case fw::Status::kTooManyExposures:
      return st + ".exposures_us: " + std::to_string(exp) + " exposures (at most " +
             std::to_string(fw::kMaxExposures) + "): " + name;
    case fw::Status::kUnknownSet: return st + ".set = " + std::to_string(s->set) + ": " + name;
    case fw::Status::kUnknownChannel: return st + ".channel = " + std::to_string(s->channel) + ": " + name;
    case fw::Status::kLevelOutOfRange: return st + ".level = " + std::to_string(s->level) + ": " + name;
    case fw::Status::kExposureOutOfRange:
      return st + ".exposures_us[" + std::to_string(exp) + "] = " + std::to_string(s->exposure_us[exp]) +
             ": " + name;
    case fw::Status::kWarmupOutOfRange:
      return st + ".warmup_us = " + std::to_string(s->warmup_us) + ": " + name;
    case fw::Status::kGapOutOfRange:
      if (step == 0xFF) return "step_gap_us = " + std::to_string(p.step_gap_us) + ": " + name;
      if (step == 0xFE) return "lead_in_us = " + std::to_string(p.lead_in_us) + ": " + name;
      return st + ".gap_us = " + std::to_string(s->gap_us) + ": " + name;
    case fw::Status::kBadTriggerMode:
      return st + ".trigger = " + std::to_string(s->trigger_mode) + ": " + name;
    case fw::Status::kNoExposures: return st + ".exposures_us: empty: " + name;
    case fw::Status::kLedOnTooLong: return st + ": LED on-time over its safety limit: " + name;
    case fw::Status::kDutyCycleExceeded: return st + ": LED duty cycle over its limit: " + name;
    case fw::Status::kDurationTooLong: return "total duration " + std::to_string(v.detail) + " ms: " + name;
    default: return name + " (detail " + std::to_string(v.detail) + ")";
  }
}

fw::Program program_from_json(const json& j, const std::string& src, const fw::Limits& limits) {
  check_header(j, src, "appfab.program", 1);
  const JsonField doc(j, src);
  fw::Program p;
  p.id = static_cast<std::uint32_t>(get_uint(doc, "id", 0xFFFFFFFFu));
  p.lead_in_us = static_cast<std::uint32_t>(get_uint(doc, "lead_in_us", 0xFFFFFFFFu, 0));
  p.step_gap_us = static_cast<std::uint32_t>(get_uint(doc, "step_gap_us", 0xFFFFFFFFu, 0));
  const JsonField steps = doc["steps"];
  if (steps.size() > fw::kMaxSteps)
    throw Error(ErrorCode::kInvalidArgument, "'" + src + "': steps: " + std::to_string(steps.size()) +
                                                 " steps (at most " + std::to_string(fw::kMaxSteps) +
                                                 "): too_many_steps");
  p.n_steps = static_cast<std::uint8_t>(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const JsonField step = steps[i].object();
    const std::string& where = step.path();
    for (const auto& [k, v] : step.json().items()) {
      static const char* known[] = {"set",          "channel", "level",   "warmup_us", "gap_us",
                                    "exposures_us", "trigger", "band_nm", "label"};
      if (std::find_if(std::begin(known), std::end(known), [&](const char* x) { return k == x; }) ==
          std::end(known))
        json_field_error(src, where + "." + k, "unknown field");
    }
    fw::Step& s = p.steps[i];
    const JsonField set = step["set"];
    if (set.json().is_string()) {
      const std::string n = set.text();
      if (n == "reflectance") {
        s.set = 0;
      } else if (n == "profile") {
        s.set = 1;
      } else {
        throw Error(ErrorCode::kInvalidArgument, "'" + src + "': " + where + ".set = \"" + n +
                                                     "\": unknown_set (use \"reflectance\" or \"profile\")");
      }
    } else {
      s.set = static_cast<std::uint8_t>(get_uint(step, "set", 255));
    }
    s.channel = static_cast<std::uint8_t>(get_uint(step, "channel", 255));
    s.level = static_cast<std::uint16_t>(get_uint(step, "level", 65535));
    s.warmup_us = static_cast<std::uint32_t>(get_uint(step, "warmup_us", 0xFFFFFFFFu, 0));
    s.gap_us = static_cast<std::uint32_t>(get_uint(step, "gap_us", 0xFFFFFFFFu, 0));
    const std::string trig = step.text_or("trigger", "hardware");
    if (trig == "hardware") {
      s.trigger_mode = static_cast<std::uint8_t>(fw::TriggerMode::kHardware);
    } else if (trig == "frame_window") {
      s.trigger_mode = static_cast<std::uint8_t>(fw::TriggerMode::kFrameWindow);
    } else {
      throw Error(ErrorCode::kInvalidArgument,
                  "'" + src + "': " + where + ".trigger = \"" + trig +
                      "\": bad_trigger_mode (use \"hardware\" or \"frame_window\")");
    }
    const JsonField e = step["exposures_us"];
    if (!e.json().is_array()) e.fail("must be an array of integers (µs)");
    if (e.size() > fw::kMaxExposures)
      throw Error(ErrorCode::kInvalidArgument,
                  "'" + src + "': " + where + ".exposures_us: " + std::to_string(e.size()) +
                      " exposures (at most " + std::to_string(fw::kMaxExposures) + "): too_many_exposures");
    s.n_exposures = static_cast<std::uint8_t>(e.size());
    for (std::size_t k = 0; k < e.size(); ++k)
      s.exposure_us[k] = static_cast<std::uint32_t>(e[k].integer(0, 0xFFFFFFFF));
  }
  const fw::Verdict v = fw::validate(p, limits);
  if (!v.ok()) throw Error(ErrorCode::kInvalidArgument, "'" + src + "': " + describe_verdict(p, v));
  return p;
}

fw::Program load_program(const std::string& path, const fw::Limits& limits) {
  return program_from_json(read_json_file(path), path, limits);
}

json program_to_json(const fw::Program& p) {
  json steps = json::array();
  for (std::uint8_t i = 0; i < p.n_steps && i < fw::kMaxSteps; ++i) {
    const fw::Step& s = p.steps[i];
    json e = json::array();
    for (std::uint8_t k = 0; k < s.n_exposures && k < fw::kMaxExposures; ++k) e.push_back(s.exposure_us[k]);
    steps.push_back({{"set", s.set < 2 ? json(set_name(s.set)) : json(s.set)},
                     {"channel", s.channel},
                     {"level", s.level},
                     {"warmup_us", s.warmup_us},
                     {"gap_us", s.gap_us},
                     {"exposures_us", e},
                     {"trigger", s.trigger_mode == 1 ? "frame_window" : "hardware"}});
  }
  return {{"format", "appfab.program"},   {"version", 1},  {"id", p.id}, {"lead_in_us", p.lead_in_us},
          {"step_gap_us", p.step_gap_us}, {"steps", steps}};
}

json edge_to_json(const fw::Edge& e) {
  return {{"tick", e.tick},         {"kind", fw::edge_kind_name(static_cast<fw::EdgeKind>(e.kind))},
          {"set", set_name(e.set)}, {"channel", e.channel},
          {"step", e.step},         {"exposure", e.exposure},
          {"level", e.level}};
}

json event_to_json(const fw::EventRecord& e) {
  return {{"program_id", e.program_id},
          {"step", e.step},
          {"exposure", e.exposure},
          {"set", set_name(e.set)},
          {"channel", e.channel},
          {"trigger_start_tick", e.trigger_start_tick},
          {"trigger_end_tick", e.trigger_end_tick},
          {"led_on_tick", e.led_on_tick},
          {"led_off_tick", e.led_off_tick},
          {"aborted", (e.flags & fw::kEventAborted) != 0}};
}

}  // namespace appfab::device
