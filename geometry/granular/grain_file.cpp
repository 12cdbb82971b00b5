// appfab.grain files (grain_file.h).
#include "appfab/granular/grain_file.h"

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"

namespace appfab::granular {

nlohmann::json grain_to_json(const GrainStats& s, const std::string& shape_name) {
  return {{"format", "appfab.grain"},
          {"version", kGrainFileVersion},
          {"shape", shape_name},
          {"ior", s.ior},
          {"absorption_per_mm", s.absorption_per_mm},
          {"radius_mm", s.radius_mm},
          {"rays", s.rays},
          {"hits", s.hits},
          {"hit_probability", s.hit_probability},
          {"hit_probability_stderr", s.hit_probability_stderr},
          {"albedo", s.albedo},
          {"g", s.g},
          {"phase_cos_bins", s.phase_table.size()},
          {"phase_density", s.phase_table},
          {"order_energy", s.order_energy}};
}

void write_grain_file(const std::string& path, const GrainStats& stats, const std::string& shape_name) {
  write_file_atomic(path, grain_to_json(stats, shape_name).dump(2) + "\n");
}

GrainStats read_grain_file(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  check_header(doc, path, "appfab.grain", kGrainFileVersion);
  const JsonField f(doc, path);
  GrainStats s;
  auto in_range = [&](const char* key, double lo, double hi, bool lo_open, const char* range) {
    const JsonField v = f[key];
    const double x = v.number();
    if (x > hi || x < lo || (lo_open && x == lo)) v.fail(nlohmann::json(x).dump() + ": must be in " + range);
    return x;
  };
  s.ior = in_range("ior", 1, 4, true, "(1, 4]");
  s.absorption_per_mm = in_range("absorption_per_mm", 0, 1e300, false, "[0, inf)");
  s.radius_mm = in_range("radius_mm", 0, 1e300, true, "(0, inf)");
  s.hit_probability = in_range("hit_probability", 0, 1, true, "(0, 1]");
  s.hit_probability_stderr = f.number_or("hit_probability_stderr", 0);
  s.albedo = in_range("albedo", 0, 1, false, "[0, 1]");
  s.rays = std::uint64_t(f["rays"].integer(1, std::int64_t(4e18)));
  s.hits = std::uint64_t(f["hits"].integer(1, std::int64_t(4e18)));
  const int bins = int(f["phase_cos_bins"].integer(2, 1000000));
  const std::vector<double> table = f["phase_density"].numbers(std::size_t(bins));
  double sum = 0;
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (table[i] < 0) f["phase_density"][i].fail(nlohmann::json(table[i]).dump() + ": must be >= 0");
    sum += table[i];
  }
  if (!(sum > 0)) f["phase_density"].fail("must not be all 0");
  s.phase = PhaseFunction::tabulated(table);
  s.phase_table = s.phase.table();
  s.g = s.phase.mean_cosine();
  if (f.has("order_energy")) s.order_energy = f["order_energy"].numbers();
  return s;
}

}  // namespace appfab::granular
