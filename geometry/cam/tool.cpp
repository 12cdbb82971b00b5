#include "appfab/cam/tool.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"

namespace appfab::cam {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

double number(const std::string& spec, const std::string& field, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw Error(ErrorCode::kInvalidArgument,
                "tool '" + spec + "': " + field + " = '" + text + "' is not a number");
  return v;
}

// A length as the user would write it (6 significant digits), not std::to_string's 309 digits of 1e308.
std::string mm(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

// The cutting data of a tool kind in <data>/cam/tools.json ("appfab.cam_tools").
struct ToolDefaults {
  double cutting_diameter_mm = 0;  // V-bits only
  double feed_mm_per_s = 0, plunge_mm_per_s = 0, spindle_rpm = 0;
};

ToolDefaults tool_defaults(const std::string& kind) {
  const std::string path = data_path("cam/tools.json");
  const nlohmann::json j = read_json_file(path);
  check_header(j, path, "appfab.cam_tools", 1);
  const JsonField d = JsonField(j, path)["defaults"][kind];
  ToolDefaults t;
  if (kind == "vbit") t.cutting_diameter_mm = d["cutting_diameter_mm"].number();
  t.feed_mm_per_s = d["feed_mm_per_s"].number();
  t.plunge_mm_per_s = d["plunge_mm_per_s"].number();
  t.spindle_rpm = d["spindle_rpm"].number();
  return t;
}

}  // namespace

double default_vbit_diameter_mm() { return tool_defaults("vbit").cutting_diameter_mm; }

Profile Tool::profile() const {
  return {kind, radius_mm(), 0.5 * tip_flat_mm,
          std::tan(0.5 * included_angle_deg * std::numbers::pi / 180.0)};
}

double Profile::operator()(double r_mm) const {
  const double r = std::clamp(r_mm, 0.0, radius_mm);
  switch (kind) {
    case ToolKind::kFlat: return 0.0;
    case ToolKind::kBall: return radius_mm - std::sqrt(std::max(0.0, radius_mm * radius_mm - r * r));
    case ToolKind::kVBit: return r <= flat_radius_mm ? 0.0 : (r - flat_radius_mm) / tan_half_angle;
  }
  return 0.0;
}

double Tool::profile_mm(double r_mm) const { return profile()(r_mm); }

double Tool::scallop_height_mm(double stepover_mm) const {
  require(stepover_mm > 0, "stepover_mm", stepover_mm, "must be > 0");
  require(stepover_mm < diameter_mm, "stepover_mm", stepover_mm,
          "must be smaller than the tool's cutting diameter " + mm(diameter_mm) + " mm");
  // The cusp between two passes a step-over s apart on a flat surface sits at s/2 from both axes:
  // its height is the tool profile there.
  return profile_mm(0.5 * stepover_mm);
}

std::string Tool::spec() const {
  std::ostringstream o;
  o.precision(6);
  switch (kind) {
    case ToolKind::kFlat: o << "flat:" << diameter_mm; break;
    case ToolKind::kBall: o << "ball:" << diameter_mm; break;
    case ToolKind::kVBit:
      o << "vbit:" << included_angle_deg << ":" << tip_flat_mm << ":" << diameter_mm;
      break;
  }
  return o.str();
}

std::string Tool::describe() const {
  std::ostringstream o;
  o.precision(6);
  switch (kind) {
    case ToolKind::kFlat: o << "flat end mill, diameter " << diameter_mm << " mm"; break;
    case ToolKind::kBall: o << "ball end mill, diameter " << diameter_mm << " mm"; break;
    case ToolKind::kVBit:
      o << "V-bit, included angle " << included_angle_deg << " deg, tip flat " << tip_flat_mm
        << " mm, cutting diameter " << diameter_mm << " mm";
      break;
  }
  o << ", " << spindle_rpm << " rpm, feed " << feed_mm_per_s << " mm/s";
  return o.str();
}

void Tool::validate() const {
  require(std::isfinite(diameter_mm) && diameter_mm > 0, "tool diameter_mm", diameter_mm, "must be > 0");
  require(diameter_mm <= kMaxToolDiameterMm, "tool diameter_mm", diameter_mm,
          "must be at most " + mm(kMaxToolDiameterMm) +
              " mm (no 3-axis mill appfab writes for holds a wider tool)");
  require(feed_mm_per_s > 0, "tool feed_mm_per_s", feed_mm_per_s, "must be > 0");
  require(plunge_mm_per_s > 0, "tool plunge_mm_per_s", plunge_mm_per_s, "must be > 0");
  require(spindle_rpm > 0, "tool spindle_rpm", spindle_rpm, "must be > 0");
  if (kind == ToolKind::kVBit) {
    require(included_angle_deg > 0 && included_angle_deg < 180, "tool included_angle_deg", included_angle_deg,
            "must be in (0, 180)");
    require(tip_flat_mm >= 0, "tool tip_flat_mm", tip_flat_mm, "must be >= 0");
    require(tip_flat_mm < diameter_mm, "tool tip_flat_mm", tip_flat_mm,
            "must be smaller than the cutting diameter " + mm(diameter_mm) + " mm");
  }
}

Tool parse_tool(const std::string& spec) {
  const auto parts = split(spec, ':');
  if (parts.empty())
    throw Error(ErrorCode::kInvalidArgument,
                "tool spec is empty (expected vbit:<deg>:<tip mm>, ball:<mm> or flat:<mm>)");
  Tool t;
  const std::string& kind = parts[0];
  auto expect = [&](std::size_t lo, std::size_t hi, const char* form) {
    if (parts.size() < lo || parts.size() > hi)
      throw Error(ErrorCode::kInvalidArgument, "tool '" + spec + "': expected " + form);
  };
  if (kind == "vbit") {
    expect(3, 4, "vbit:<included angle deg>:<tip flat diameter mm>[:<cutting diameter mm>]");
    t.kind = ToolKind::kVBit;
    t.included_angle_deg = number(spec, "included angle", parts[1]);
    t.tip_flat_mm = number(spec, "tip flat diameter", parts[2]);
  } else if (kind == "ball") {
    expect(2, 2, "ball:<diameter mm>");
    t.kind = ToolKind::kBall;
    t.diameter_mm = number(spec, "diameter", parts[1]);
  } else if (kind == "flat") {
    expect(2, 2, "flat:<diameter mm>");
    t.kind = ToolKind::kFlat;
    t.diameter_mm = number(spec, "diameter", parts[1]);
  } else {
    throw Error(ErrorCode::kInvalidArgument,
                "tool '" + spec + "': unknown kind '" + kind + "' (expected vbit, ball or flat)");
  }
  const ToolDefaults d = tool_defaults(kind);
  if (t.kind == ToolKind::kVBit)
    t.diameter_mm = parts.size() == 4 ? number(spec, "cutting diameter", parts[3]) : d.cutting_diameter_mm;
  t.feed_mm_per_s = d.feed_mm_per_s;
  t.plunge_mm_per_s = d.plunge_mm_per_s;
  t.spindle_rpm = d.spindle_rpm;
  try {
    t.validate();
  } catch (const Error& e) {
    throw Error(ErrorCode::kInvalidArgument, "tool '" + spec + "': " + e.what());
  }
  return t;
}

}  // namespace appfab::cam
