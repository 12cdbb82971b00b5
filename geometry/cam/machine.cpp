#include "appfab/cam/machine.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"

namespace appfab::cam {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

double non_negative(const JsonField& f) {
  const double v = f.number();
  if (!(v >= 0)) f.fail(num(v) + ": must be >= 0");
  return v;
}

double positive(const JsonField& f) {
  const double v = f.number();
  if (!(v > 0)) f.fail(num(v) + ": must be > 0");
  return v;
}

Range range(const JsonField& f) {
  Range r{non_negative(f["min"]), non_negative(f["max"])};
  if (r.max < r.min) f.fail("max < min");
  return r;
}

}  // namespace

Machine load_machine_file(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  check_header(j, path, "appfab.cam_machine", 1);
  const JsonField doc(j, path);
  Machine m;
  m.name = doc["name"].text();
  m.description = doc.text_or("description", "");
  m.provenance = doc.text_or("provenance", "");
  m.send = doc.text_or("send", "");
  if (m.name.empty()) doc["name"].fail("is empty");
  const JsonField language = doc["language"];
  const std::string lang = language.text();
  if (lang == "rml1")
    m.language = Language::kRml1;
  else if (lang == "gcode")
    m.language = Language::kGcode;
  else
    language.fail("'" + lang + "' (expected rml1 or gcode)");
  m.work_x_mm = positive(doc["work_area_mm"]["x"]);
  m.work_y_mm = positive(doc["work_area_mm"]["y"]);
  m.z_travel_mm = positive(doc["z_travel_mm"]);
  m.coordinate_step_mm = positive(doc["coordinate_step_mm"]);
  m.feed_xy_mm_per_s = range(doc["feed_xy_mm_per_s"]);
  m.feed_z_mm_per_s = range(doc["feed_z_mm_per_s"]);
  m.spindle_rpm = range(doc["spindle_rpm"]);
  m.rapid_xy_mm_per_s = positive(doc["rapid_xy_mm_per_s"]);
  m.rapid_z_mm_per_s = positive(doc["rapid_z_mm_per_s"]);
  if (const auto u = doc.find("unconfirmed")) m.unconfirmed = u->texts();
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
