// Spectrum — a sampled spectral quantity (reflectance factor, relative spectral power) over
// wavelength in nm, and the CSV tables the colour data ship in (data/color/, docs/colour.md).
//
// Contract
//   wavelengths_nm are strictly ascending and finite, with no step wider than rules.max_step_nm (a
//   gap); values are finite, one per wavelength, and >= 0 when rules.non_negative (reflectances and
//   illuminant powers are). validate_spectrum() throws Error(kFormat) naming `what` (the file and
//   column, "'R.csv' column 's3'") and the wavelength at fault:
//     "'R.csv' column 's3': wavelength 420 nm follows 400 nm: a gap of 20 nm exceeds 10 nm".
//   at(λ) interpolates linearly between samples and holds the end values outside the range (the
//   extrapolation CIE 15:2004 recommends for colorimetry of truncated data).
//   read_spectrum_table(path, rules): '#' lines first (the provenance, kept), then a header row
//   "wavelength_nm,<name>,...", then one row per wavelength; every column is validated with `rules`.
//   Errors: Error(kIo) for a file that cannot be read, Error(kFormat) naming the file, line and
//   field for a malformed row (a number that is not finite, a missing or extra cell).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace appfab::color {

struct SpectrumRules {
  double max_step_nm = 10.0;  // widest allowed spacing of two samples (a wider one is a gap)
  bool non_negative = true;   // reflectances and illuminant powers are >= 0
  std::size_t min_samples = 2;
};

struct Spectrum {
  std::vector<double> wavelengths_nm;
  std::vector<double> values;

  std::size_t size() const { return wavelengths_nm.size(); }
  // Linear interpolation; the end values outside [front, back] (CIE 15:2004).
  double at(double wavelength_nm) const;
  // The spectrum sampled at each of `grid_nm` with at().
  std::vector<double> sample(const std::vector<double>& grid_nm) const;
};

void validate_spectrum(const Spectrum& s, const std::string& what, const SpectrumRules& rules = {});

struct SpectrumTable {
  std::string path;
  std::vector<std::string> provenance;  // the '#' lines, without '#'
  std::vector<double> wavelengths_nm;
  std::vector<std::string> names;            // column names after wavelength_nm
  std::vector<std::vector<double>> columns;  // [column][wavelength]

  // Column by index / by name (Error(kNotFound) naming the file and the column).
  Spectrum column(std::size_t i) const;
  Spectrum column(const std::string& name) const;
};

SpectrumTable read_spectrum_table(const std::string& path, const SpectrumRules& rules = {});
// Parses CSV text as read_spectrum_table does; `path` names it in errors.
SpectrumTable parse_spectrum_table(const std::string& text, const std::string& path,
                                   const SpectrumRules& rules = {});

// lo, lo + step, ..., hi (inclusive; hi - lo a multiple of step to 1e-9).
std::vector<double> wavelength_grid(double lo_nm, double hi_nm, double step_nm);

}  // namespace appfab::color
