#include "appfab/cam/post.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_file.h"

namespace appfab::cam {
namespace {

std::string fixed(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  double r = std::round(v * scale) / scale;
  if (r == 0) r = 0.0;  // no "-0.000"
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, r);
  return buf;
}

// G-code comments end at the first ')' and may not nest: brackets instead of parentheses.
std::string comment_text(std::string s) {
  for (char& c : s) {
    if (c == '(') c = '[';
    if (c == ')') c = ']';
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

// Z goes up to the next step (away from the design: never a gouge from rounding).
std::string fixed_up(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return fixed(std::ceil(v * scale - 1e-6) / scale, decimals);
}

struct Out {
  double x, y, z;
};
Out to_output(const Setup& su, const Move& m) {
  return {m.x_mm - su.offset_x_mm, m.y_mm - su.offset_y_mm, m.z_mm - su.offset_z_mm};
}

// One "(appfab-setup key=value)" comment per field of setup_json (short lines for every G-code reader).
std::string setup_comments(const Setup& su);

double stock_bottom_model(const Setup& su) {
  return su.safe_z_mm - su.stock.safe_clearance_mm - su.stock.z_mm;
}

}  // namespace

nlohmann::json setup_json(const Setup& su) {
  return {{"origin", origin_name(su.origin)},
          {"stock_x0_mm", su.stock_x0_mm},
          {"stock_y0_mm", su.stock_y0_mm},
          {"stock_mm", {su.stock.x_mm, su.stock.y_mm, su.stock.z_mm}},
          {"stock_bottom_model_mm", stock_bottom_model(su)},
          {"clamp_margin_mm", su.stock.clamp_margin_mm},
          {"safe_clearance_mm", su.stock.safe_clearance_mm},
          {"safe_z_model_mm", su.safe_z_mm},
          {"offset_mm", {su.offset_x_mm, su.offset_y_mm, su.offset_z_mm}}};
}

Setup setup_from_json(const JsonField& f) {
  f.object();
  Setup su;
  const JsonField origin = f["origin"];
  const std::string name = origin.text();
  if (name != "model" && name != "stock-corner" && name != "stock-centre" && name != "stock-center")
    origin.fail("'" + name + "': expected model, stock-corner or stock-centre");
  su.origin = parse_origin(name);
  su.stock_x0_mm = f["stock_x0_mm"].number();
  su.stock_y0_mm = f["stock_y0_mm"].number();
  const std::vector<double> stock = f["stock_mm"].numbers(3);
  su.stock.x_mm = stock[0], su.stock.y_mm = stock[1], su.stock.z_mm = stock[2];
  su.stock.clamp_margin_mm = f["clamp_margin_mm"].number();
  su.stock.safe_clearance_mm = f["safe_clearance_mm"].number();
  su.safe_z_mm = f["safe_z_model_mm"].number();
  const std::vector<double> offset = f["offset_mm"].numbers(3);
  su.offset_x_mm = offset[0], su.offset_y_mm = offset[1], su.offset_z_mm = offset[2];
  return su;
}

SummaryFile read_summary(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  check_header(j, path, "appfab.cam_summary", kCamSummaryVersion);
  const JsonField doc(j, path);
  SummaryFile s;
  s.setup = setup_from_json(doc["setup"]);
  s.operations = static_cast<int>(doc["tools"].array().size());
  return s;
}

namespace {
std::string setup_comments(const Setup& su) {
  std::ostringstream o;
  const nlohmann::json j = setup_json(su);
  for (const auto& [k, v] : j.items()) o << "(appfab-setup " << k << "=" << v.dump() << ")\n";
  return o.str();
}
}  // namespace

nlohmann::json summary_json(const Plan& plan) {
  const PlanSummary& s = plan.summary;
  nlohmann::json tools = nlohmann::json::array();
  for (const auto& op : plan.operations)
    tools.push_back({{"operation", op.name}, {"tool", op.tool.spec()}, {"description", op.tool.describe()}});
  const Bounds& b = s.bounds_mm;
  return {{"format", "appfab.cam_summary"},
          {"version", kCamSummaryVersion},
          {"job", plan.job},
          {"machine", plan.machine.name},
          {"language", plan.machine.language == Language::kRml1 ? "rml1" : "gcode"},
          {"tools", tools},
          {"toolpoints", s.toolpoints},
          {"points_before_simplify", s.points_before_simplify},
          {"estimated_minutes", s.estimated_minutes},
          {"bounds_mm",
           {{"x", {{"min", b.x_min}, {"max", b.x_max}}},
            {"y", {{"min", b.y_min}, {"max", b.y_max}}},
            {"z", {{"min", b.z_min}, {"max", b.z_max}}}}},
          {"max_gouge_mm", s.max_gouge_mm},
          {"scallop_mm", s.scallop_mm},
          {"unreached_mm", s.unreached_mm},
          {"planning_pixel_mm", s.planning_pixel_mm},
          {"cusp_fill_segments", s.cusp_fill_segments},
          {"cusp_excess_mm", s.cusp_excess_mm},
          {"setup", setup_json(plan.setup)}};
}

std::string write_gcode(const Plan& plan) {
  const Setup& su = plan.setup;
  const Machine& m = plan.machine;
  std::ostringstream o;
  o << "%\n";
  o << "(appfab cam: job " << comment_text(plan.job) << ")\n";
  o << "(machine: " << comment_text(m.name + ", " + m.description) << ")\n";
  for (const auto& op : plan.operations)
    o << "(tool " << op.name << ": " << comment_text(op.tool.describe()) << ")\n";
  o << "(stock: " << su.stock.x_mm << " x " << su.stock.y_mm << " x " << su.stock.z_mm << " mm, origin "
    << origin_name(su.origin) << ")\n";
  o << "(estimated time: " << fixed(plan.summary.estimated_minutes, 1) << " min, " << plan.summary.toolpoints
    << " toolpoints, scallop " << fixed(plan.summary.scallop_mm, 4) << " mm)\n";
  o << setup_comments(su);
  o << "G21 G90 G17 G94\n";
  const double safe = su.safe_z_mm - su.offset_z_mm;
  o << "G0 Z" << fixed(safe, 3) << "\n";
  double last_f = -1;
  for (const auto& op : plan.operations) {
    if (!m.spindle_rpm.contains(op.tool.spindle_rpm))
      throw Error(ErrorCode::kInvalidArgument,
                  "spindle " + std::to_string(op.tool.spindle_rpm) + " rpm outside " + m.name + "'s range");
    o << "(operation " << op.name << ")\n";
    o << "S" << fixed(op.tool.spindle_rpm, 0) << " M3\n";
    for (const auto& mv : op.moves) {
      const Out p = to_output(su, mv);
      if (mv.type == MoveType::kRapid) {
        o << "G0 X" << fixed(p.x, 3) << " Y" << fixed(p.y, 3) << " Z" << fixed_up(p.z, 3) << "\n";
      } else {
        o << "G1 X" << fixed(p.x, 3) << " Y" << fixed(p.y, 3) << " Z" << fixed_up(p.z, 3);
        const double f = mv.feed_mm_per_s * 60.0;
        if (f != last_f) o << " F" << fixed(f, 1);
        last_f = f;
        o << "\n";
      }
    }
    o << "G0 Z" << fixed(safe, 3) << "\nM5\n";
  }
  o << "M2\n%\n";
  return o.str();
}

std::string write_rml(const Plan& plan) {
  const Setup& su = plan.setup;
  const Machine& m = plan.machine;
  const double step = m.language == Language::kRml1 ? m.coordinate_step_mm : 0.01;
  auto units = [&](double v, const char* axis) {
    const double u = axis[0] == 'z' ? std::ceil(v / step - 1e-6) : std::round(v / step);
    if (std::abs(u) > 8388607.0)
      throw Error(ErrorCode::kInvalidArgument, std::string("RML-1: ") + axis + " = " + std::to_string(v) +
                                                   " mm does not fit the long parameter range");
    return static_cast<long>(u);
  };
  std::ostringstream o;
  o << ";;^IN;^PA;";
  double last_v = -1;
  auto speed = [&](double v) {
    if (v != last_v) o << "V" << fixed(v, 1) << ";";
    last_v = v;
  };
  auto pos = [&](const Out& p) {
    o << "Z" << units(p.x, "x") << "," << units(p.y, "y") << "," << units(p.z, "z") << ";\n";
  };
  const double safe = su.safe_z_mm - su.offset_z_mm;
  o << "\n";
  speed(m.rapid_z_mm_per_s);
  bool first = true;
  for (const auto& op : plan.operations) {
    o << "!RC" << fixed(op.tool.spindle_rpm, 0) << ";!MC1;\n";
    for (const auto& mv : op.moves) {
      Out p = to_output(su, mv);
      if (first) {  // climb to safe Z at the current XY first: RML-1 has no Z-only 3-D move
        speed(m.rapid_z_mm_per_s);
        o << "!ZM" << units(safe, "z") << ";\n";
        first = false;
      }
      // RML-1 has no rapid: the fast moves are Z moves at the machine's rapid speed.
      speed(mv.type == MoveType::kRapid ? m.rapid_xy_mm_per_s : mv.feed_mm_per_s);
      pos(p);
    }
    o << "!MC0;\n";
  }
  return o.str();
}

void write_plan(const Plan& plan, const std::string& out_path, Language language) {
  const std::string text = language == Language::kRml1 ? write_rml(plan) : write_gcode(plan);
  nlohmann::json summary = summary_json(plan);
  summary["toolpath"] = out_path;
  summary["toolpath_language"] = language == Language::kRml1 ? "rml1" : "gcode";
  // The toolpath first, its summary last: a summary never describes a toolpath that is not there
  // (a failed summary write takes the new toolpath away again).
  write_file_atomic(out_path, text);
  try {
    write_file_atomic(out_path + ".json", summary.dump(2) + "\n");
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(out_path, ignored);
    throw;
  }
}

}  // namespace appfab::cam
