#include "appfab/cam/machine.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/io/json_file.h"

namespace appfab::cam {
namespace {

double num(const nlohmann::json& j, const std::string& path, const std::string& file) {
  const nlohmann::json* p = &j;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!p->is_object() || !p->contains(key))
      throw Error(ErrorCode::kFormat, "'" + file + "': missing field '" + path + "'");
    p = &(*p)[key];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (!p->is_number())
    throw Error(ErrorCode::kFormat, "'" + file + "': field '" + path + "' must be a number");
  const double v = p->get<double>();
  if (!(v >= 0)) throw Error(ErrorCode::kFormat, "'" + file + "': field '" + path + "' must be >= 0");
  return v;
}

Range range(const nlohmann::json& j, const std::string& key, const std::string& file) {
  Range r{num(j, key + ".min", file), num(j, key + ".max", file)};
  if (r.max < r.min) throw Error(ErrorCode::kFormat, "'" + file + "': field '" + key + "': max < min");
  return r;
}

}  // namespace

Machine load_machine_file(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  check_json_format(j, path, "appfab.cam_machine", 1);
  Machine m;
  m.name = json_string(j, "name", path);
  m.description = json_string_or(j, "description", "", path);
  m.provenance = json_string_or(j, "provenance", "", path);
  m.send = json_string_or(j, "send", "", path);
  if (m.name.empty()) throw Error(ErrorCode::kFormat, "'" + path + "': field 'name' is empty");
  const std::string lang = json_string(j, "language", path);
  if (lang == "rml1")
    m.language = Language::kRml1;
  else if (lang == "gcode")
    m.language = Language::kGcode;
  else
    throw Error(ErrorCode::kFormat,
                "'" + path + "': field 'language' = '" + lang + "' (expected rml1 or gcode)");
  m.work_x_mm = num(j, "work_area_mm.x", path);
  m.work_y_mm = num(j, "work_area_mm.y", path);
  m.z_travel_mm = num(j, "z_travel_mm", path);
  m.coordinate_step_mm = num(j, "coordinate_step_mm", path);
  m.feed_xy_mm_per_s = range(j, "feed_xy_mm_per_s", path);
  m.feed_z_mm_per_s = range(j, "feed_z_mm_per_s", path);
  m.spindle_rpm = range(j, "spindle_rpm", path);
  m.rapid_xy_mm_per_s = num(j, "rapid_xy_mm_per_s", path);
  m.rapid_z_mm_per_s = num(j, "rapid_z_mm_per_s", path);
  if (m.coordinate_step_mm <= 0 || m.rapid_xy_mm_per_s <= 0 || m.rapid_z_mm_per_s <= 0 || m.work_x_mm <= 0 ||
      m.work_y_mm <= 0 || m.z_travel_mm <= 0)
    throw Error(ErrorCode::kFormat,
                "'" + path + "': work area, Z travel, coordinate step and rapid rates must be > 0");
  if (j.contains("unconfirmed")) {
    const nlohmann::json& u = j["unconfirmed"];
    if (!u.is_array())
      throw Error(ErrorCode::kFormat, "'" + path + "': field 'unconfirmed' must be an array of strings");
    for (std::size_t k = 0; k < u.size(); ++k) {
      if (!u[k].is_string())
        throw Error(ErrorCode::kFormat, "'" + path + "': field 'unconfirmed[" + std::to_string(k) +
                                            "]' must be a string, got " + u[k].type_name());
      m.unconfirmed.push_back(u[k].get<std::string>());
    }
  }
  return m;
}

std::vector<std::string> known_machines() {
  std::vector<std::string> names;
  const std::filesystem::path dir = std::filesystem::path(data_dir()) / "cam" / "machines";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Machine load_machine(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(data_dir()) / "cam" / "machines" / (name + ".json");
  if (name.empty() || name.find('/') != std::string::npos || !std::filesystem::exists(p)) {
    std::string list;
    for (const auto& n : known_machines()) list += (list.empty() ? "" : ", ") + n;
    throw Error(ErrorCode::kNotFound, "unknown machine '" + name + "' (known: " + list + ")");
  }
  return load_machine_file(p.string());
}

}  // namespace appfab::cam
