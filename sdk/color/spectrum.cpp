#include "appfab/color/spectrum.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"

namespace appfab::color {

namespace {
std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
[[noreturn]] void fail(const std::string& what, const std::string& why) {
  throw Error(ErrorCode::kFormat, what + ": " + why);
}
}  // namespace

double Spectrum::at(double wavelength_nm) const {
  const auto& w = wavelengths_nm;
  if (w.empty()) throw Error(ErrorCode::kInvalidArgument, "spectrum: no samples");
  if (wavelength_nm <= w.front()) return values.front();
  if (wavelength_nm >= w.back()) return values.back();
  const auto it = std::upper_bound(w.begin(), w.end(), wavelength_nm);
  const std::size_t i = std::size_t(it - w.begin()) - 1;
  const double t = (wavelength_nm - w[i]) / (w[i + 1] - w[i]);
  return values[i] + t * (values[i + 1] - values[i]);
}

std::vector<double> Spectrum::sample(const std::vector<double>& grid_nm) const {
  std::vector<double> out(grid_nm.size());
  for (std::size_t i = 0; i < grid_nm.size(); ++i) out[i] = at(grid_nm[i]);
  return out;
}

void validate_spectrum(const Spectrum& s, const std::string& what, const SpectrumRules& rules) {
  if (s.values.size() != s.wavelengths_nm.size())
    fail(what, std::to_string(s.values.size()) + " values for " + std::to_string(s.wavelengths_nm.size()) +
                   " wavelengths");
  if (s.size() < rules.min_samples)
    fail(what,
         std::to_string(s.size()) + " samples: at least " + std::to_string(rules.min_samples) + " needed");
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double w = s.wavelengths_nm[i], v = s.values[i];
    if (!std::isfinite(w)) fail(what, "wavelength #" + std::to_string(i) + " = " + num(w) + ": not finite");
    if (!(w > 0)) fail(what, "wavelength " + num(w) + " nm: must be > 0");
    if (!std::isfinite(v)) fail(what, "value at " + num(w) + " nm = " + num(v) + ": not finite");
    if (rules.non_negative && v < 0) fail(what, "value at " + num(w) + " nm = " + num(v) + ": negative");
    if (i > 0) {
      const double prev = s.wavelengths_nm[i - 1];
      if (!(w > prev))
        fail(what, "wavelength " + num(w) + " nm follows " + num(prev) +
                       " nm: wavelengths must be strictly ascending");
      if (w - prev > rules.max_step_nm + 1e-9)
        fail(what, "wavelength " + num(w) + " nm follows " + num(prev) + " nm: a gap of " + num(w - prev) +
                       " nm exceeds " + num(rules.max_step_nm) + " nm");
    }
  }
}

Spectrum SpectrumTable::column(std::size_t i) const {
  if (i >= columns.size())
    throw Error(ErrorCode::kNotFound, "'" + path + "': no column #" + std::to_string(i) + " (" +
                                          std::to_string(columns.size()) + " columns)");
  return Spectrum{wavelengths_nm, columns[i]};
}

Spectrum SpectrumTable::column(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw Error(ErrorCode::kNotFound, "'" + path + "': no column '" + name + "'");
  return column(std::size_t(it - names.begin()));
}

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\r' || cell.back() == '\t'))
      cell.pop_back();
    std::size_t a = 0;
    while (a < cell.size() && (cell[a] == ' ' || cell[a] == '\t')) ++a;
    out.push_back(cell.substr(a));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}
}  // namespace

SpectrumTable parse_spectrum_table(const std::string& text, const std::string& path,
                                   const SpectrumRules& rules) {
  SpectrumTable t;
  t.path = path;
  const std::string file = "'" + path + "'";
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (!header)
        t.provenance.push_back(line.size() > 1 && line[1] == ' ' ? line.substr(2) : line.substr(1));
      continue;
    }
    const auto cells = split(line);
    const std::string where = file + " line " + std::to_string(line_no);
    if (!header) {
      if (cells.size() < 2 || cells[0] != "wavelength_nm")
        fail(where, "header must be 'wavelength_nm,<column>,...'");
      t.names.assign(cells.begin() + 1, cells.end());
      t.columns.assign(t.names.size(), {});
      header = true;
      continue;
    }
    if (cells.size() != t.names.size() + 1)
      fail(where,
           std::to_string(cells.size()) + " fields, the header has " + std::to_string(t.names.size() + 1));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string field = c == 0 ? std::string("wavelength_nm") : t.names[c - 1];
      const char* s = cells[c].c_str();
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(s, &end);
      if (cells[c].empty() || end != s + cells[c].size() || !std::isfinite(v) || errno == ERANGE)
        fail(where, "field '" + field + "' = '" + cells[c] + "': not a finite number");
      if (c == 0)
        t.wavelengths_nm.push_back(v);
      else
        t.columns[c - 1].push_back(v);
    }
  }
  if (!header) fail(file, "no header row 'wavelength_nm,...'");
  for (std::size_t c = 0; c < t.names.size(); ++c)
    validate_spectrum(Spectrum{t.wavelengths_nm, t.columns[c]}, file + " column '" + t.names[c] + "'", rules);
  return t;
}

SpectrumTable read_spectrum_table(const std::string& path, const SpectrumRules& rules) {
  return parse_spectrum_table(read_file(path, std::uint64_t{64} << 20), path, rules);
}

std::vector<double> wavelength_grid(double lo_nm, double hi_nm, double step_nm) {
  if (!(step_nm > 0) || !std::isfinite(lo_nm) || !std::isfinite(hi_nm) || !(hi_nm >= lo_nm))
    throw Error(ErrorCode::kInvalidArgument, "wavelength grid " + num(lo_nm) + ".." + num(hi_nm) + " step " +
                                                 num(step_nm) + " nm: need lo <= hi and step > 0");
  const double n = (hi_nm - lo_nm) / step_nm;
  const long count = std::lround(n);
  if (std::abs(n - double(count)) > 1e-9)
    throw Error(ErrorCode::kInvalidArgument, "wavelength grid " + num(lo_nm) + ".." + num(hi_nm) +
                                                 ": not a multiple of the step " + num(step_nm) + " nm");
  std::vector<double> g(std::size_t(count) + 1);
  for (long i = 0; i <= count; ++i) g[std::size_t(i)] = lo_nm + double(i) * step_nm;
  return g;
}

}  // namespace appfab::color
