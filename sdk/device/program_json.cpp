// Programs as JSON (see appfab/device/program_json.h; schema in docs/formats.md).
#include "appfab/device/program_json.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_file.h"

namespace appfab::device {
namespace {

using nlohmann::json;

[[noreturn]] void format_error(const std::string& src, const std::string& what) {
  throw Error(ErrorCode::kFormat, "'" + src + "': " + what);
}

std::uint64_t get_uint(const json& obj, const char* key, const std::string& where, const std::string& src,
                       std::uint64_t max, std::optional<std::uint64_t> fallback = std::nullopt) {
  if (!obj.contains(key)) {
    if (fallback) return *fallback;
    format_error(src, "missing field '" + where + key + "'");
  }
  const json& v = obj.at(key);
  if (!v.is_number_integer() && !v.is_number_unsigned())
    format_error(src, "'" + where + key + "' must be an integer, got " + v.dump());
  if (v.is_number_integer() && v.get<std::int64_t>() < 0)
    format_error(src, "'" + where + key + "' = " + v.dump() + ": must be >= 0");
  const std::uint64_t u = v.get<std::uint64_t>();
  if (u > max)
    format_error(src, "'" + where + key + "' = " + v.dump() + ": must be <= " + std::to_string(max));
  return u;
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

fw::Program program_from_json(const json& doc, const std::string& src, const fw::Limits& limits) {
  if (!doc.is_object()) format_error(src, "a program must be a JSON object");
  if (!doc.contains("format") || doc["format"] != "appfab.program")
    format_error(src, "format is " +
                          (doc.contains("format") ? doc["format"].dump() : std::string("missing")) +
                          ", expected \"appfab.program\"");
  const std::uint64_t version = get_uint(doc, "version", "", src, 1000);
  if (version != 1)
    format_error(src, "version " + std::to_string(version) + " is not supported (this build reads 1)");
  fw::Program p;
  p.id = static_cast<std::uint32_t>(get_uint(doc, "id", "", src, 0xFFFFFFFFu));
  p.lead_in_us = static_cast<std::uint32_t>(get_uint(doc, "lead_in_us", "", src, 0xFFFFFFFFu, 0));
  p.step_gap_us = static_cast<std::uint32_t>(get_uint(doc, "step_gap_us", "", src, 0xFFFFFFFFu, 0));
  if (!doc.contains("steps") || !doc["steps"].is_array()) format_error(src, "'steps' must be an array");
  const json& steps = doc["steps"];
  if (steps.size() > fw::kMaxSteps)
    throw Error(ErrorCode::kInvalidArgument, "'" + src + "': steps: " + std::to_string(steps.size()) +
                                                 " steps (at most " + std::to_string(fw::kMaxSteps) +
                                                 "): too_many_steps");
  p.n_steps = static_cast<std::uint8_t>(steps.size());
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const json& j = steps[i];
    const std::string where = "steps[" + std::to_string(i) + "].";
    if (!j.is_object()) format_error(src, "'" + where.substr(0, where.size() - 1) + "' must be an object");
    for (const auto& [k, v] : j.items()) {
      static const char* known[] = {"set",          "channel", "level",   "warmup_us", "gap_us",
                                    "exposures_us", "trigger", "band_nm", "label"};
      if (std::find_if(std::begin(known), std::end(known), [&](const char* x) { return k == x; }) ==
          std::end(known))
        format_error(src, "unknown field '" + where + k + "'");
    }
    fw::Step& s = p.steps[i];
    if (!j.contains("set")) format_error(src, "missing field '" + where + "set'");
    if (j["set"].is_string()) {
      const std::string n = j["set"];
      if (n == "reflectance") {
        s.set = 0;
      } else if (n == "profile") {
        s.set = 1;
      } else {
        throw Error(ErrorCode::kInvalidArgument, "'" + src + "': " + where + "set = \"" + n +
                                                     "\": unknown_set (use \"reflectance\" or \"profile\")");
      }
    } else {
      s.set = static_cast<std::uint8_t>(get_uint(j, "set", where, src, 255));
    }
    s.channel = static_cast<std::uint8_t>(get_uint(j, "channel", where, src, 255));
    s.level = static_cast<std::uint16_t>(get_uint(j, "level", where, src, 65535));
    s.warmup_us = static_cast<std::uint32_t>(get_uint(j, "warmup_us", where, src, 0xFFFFFFFFu, 0));
    s.gap_us = static_cast<std::uint32_t>(get_uint(j, "gap_us", where, src, 0xFFFFFFFFu, 0));
    const std::string trig = json_string_or(j, "trigger", "hardware", src, where.substr(0, where.size() - 1));
    if (trig == "hardware") {
      s.trigger_mode = static_cast<std::uint8_t>(fw::TriggerMode::kHardware);
    } else if (trig == "frame_window") {
      s.trigger_mode = static_cast<std::uint8_t>(fw::TriggerMode::kFrameWindow);
    } else {
      throw Error(ErrorCode::kInvalidArgument,
                  "'" + src + "': " + where + "trigger = \"" + trig +
                      "\": bad_trigger_mode (use \"hardware\" or \"frame_window\")");
    }
    if (!j.contains("exposures_us") || !j["exposures_us"].is_array())
      format_error(src, "'" + where + "exposures_us' must be an array of integers (µs)");
    const json& e = j["exposures_us"];
    if (e.size() > fw::kMaxExposures)
      throw Error(ErrorCode::kInvalidArgument,
                  "'" + src + "': " + where + "exposures_us: " + std::to_string(e.size()) +
                      " exposures (at most " + std::to_string(fw::kMaxExposures) + "): too_many_exposures");
    s.n_exposures = static_cast<std::uint8_t>(e.size());
    for (std::size_t k = 0; k < e.size(); ++k) {
      if (!e[k].is_number_unsigned() && !(e[k].is_number_integer() && e[k].get<std::int64_t>() >= 0))
        format_error(src, "'" + where + "exposures_us[" + std::to_string(k) + "]' must be an integer >= 0");
      const std::uint64_t v = e[k].get<std::uint64_t>();
      if (v > 0xFFFFFFFFu)
        format_error(src, "'" + where + "exposures_us[" + std::to_string(k) + "]' too large");
      s.exposure_us[k] = static_cast<std::uint32_t>(v);
    }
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
