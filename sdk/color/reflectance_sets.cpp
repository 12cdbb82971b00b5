#include "appfab/color/reflectance_sets.h"

#include <map>
#include <mutex>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"

namespace appfab::color {

std::vector<std::string> reflectance_set_names() { return {"munsell", "vrhel"}; }

namespace {
struct SetFile {
  const char* file;
  double lo_nm, hi_nm;  // the measured range (the Munsell file is zero-padded outside 400–700 nm)
};
const SetFile* find_set(std::string_view name) {
  static const std::map<std::string, SetFile, std::less<>> sets{
      {"munsell", {"color/munsell_nickerson.csv", 400.0, 700.0}},
      {"vrhel", {"color/vrhel.csv", 390.0, 730.0}},
  };
  const auto it = sets.find(name);
  return it == sets.end() ? nullptr : &it->second;
}
const SpectrumTable& table(std::string_view name, const SetFile& f) {
  static std::mutex mu;
  static std::map<std::string, SpectrumTable, std::less<>> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(name);
  if (it == cache.end()) {
    SpectrumRules rules;
    rules.max_step_nm = 5.0;
    it = cache.emplace(std::string(name), read_spectrum_table(data_path(f.file), rules)).first;
  }
  return it->second;
}
}  // namespace

Eigen::MatrixXd reflectance_set(std::string_view name, const std::vector<double>& grid_nm) {
  const SetFile* f = find_set(name);
  if (!f)
    throw Error(ErrorCode::kInvalidArgument,
                "reflectance set = '" + std::string(name) + "': unknown (known: munsell, vrhel)");
  const SpectrumTable& t = table(name, *f);
  // Only the measured range: outside it the Munsell file holds zeros, not data.
  Spectrum measured;
  Eigen::MatrixXd out(Eigen::Index(grid_nm.size()), Eigen::Index(t.columns.size()));
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    measured.wavelengths_nm.clear();
    measured.values.clear();
    for (std::size_t i = 0; i < t.wavelengths_nm.size(); ++i)
      if (t.wavelengths_nm[i] >= f->lo_nm && t.wavelengths_nm[i] <= f->hi_nm) {
        measured.wavelengths_nm.push_back(t.wavelengths_nm[i]);
        measured.values.push_back(t.columns[c][i]);
      }
    for (std::size_t j = 0; j < grid_nm.size(); ++j)
      out(Eigen::Index(j), Eigen::Index(c)) = measured.at(grid_nm[j]);
  }
  return out;
}

Reconstructor default_reconstructor(const BandResponses& responses) {
  return Reconstructor::train(responses, reflectance_set("munsell", responses.wavelengths_nm),
                              ReconstructionOptions{});
}

}  // namespace appfab::color
