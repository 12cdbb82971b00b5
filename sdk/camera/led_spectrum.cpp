#include "appfab/camera/led_spectrum.h"

#include <algorithm>
#include <cmath>

#include "appfab/core/error.h"
#include "appfab/io/json_fields.h"

namespace appfab::camera {
namespace {

constexpr double kFourLn2 = 2.772588722239781;  // 4 ln 2: exp(−4 ln 2 x²/FWHM²) is ½ at x = FWHM/2
constexpr double kGaussianSupportFwhm = 2.0;    // ± 2 FWHM: S = 2^-16 of its peak there

// ∫ S and ∫ λ S: exact per segment for a table (S linear between its points), composite Simpson
// on 400 panels over ± 2 FWHM for a Gaussian.
std::pair<double, double> moments(const LedSpectrum& s) {
  double m0 = 0, m1 = 0;
  if (s.model == "table") {
    for (std::size_t i = 0; i + 1 < s.wavelength_nm.size(); ++i) {
      const double x0 = s.wavelength_nm[i], x1 = s.wavelength_nm[i + 1], h = x1 - x0;
      const double s0 = s.relative_power[i], s1 = s.relative_power[i + 1];
      m0 += h * (s0 + s1) / 2;
      m1 += h * (s0 * (2 * x0 + x1) + s1 * (x0 + 2 * x1)) / 6;
    }
    return {m0, m1};
  }
  const auto [lo, hi] = s.support_nm();
  const int n = 400;
  for (int i = 0; i <= n; ++i) {
    const double l = lo + (hi - lo) * i / n;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const double v = s.relative_power_at(l);
    m0 += w * v;
    m1 += w * v * l;
  }
  return {m0, m1};
}

}  // namespace

double LedSpectrum::relative_power_at(double l) const {
  if (model == "gaussian") {
    const auto [lo, hi] = support_nm();
    if (l < lo || l > hi) return 0.0;
    const double x = (l - peak_nm) / fwhm_nm;
    return std::exp(-kFourLn2 * x * x);
  }
  if (wavelength_nm.empty() || l < wavelength_nm.front() || l > wavelength_nm.back()) return 0.0;
  const auto it = std::upper_bound(wavelength_nm.begin(), wavelength_nm.end(), l);
  if (it == wavelength_nm.end()) return relative_power.back();
  const std::size_t i = static_cast<std::size_t>(it - wavelength_nm.begin());
  const double f = (l - wavelength_nm[i - 1]) / (wavelength_nm[i] - wavelength_nm[i - 1]);
  return (1 - f) * relative_power[i - 1] + f * relative_power[i];
}

std::pair<double, double> LedSpectrum::support_nm() const {
  if (model == "gaussian")
    return {peak_nm - kGaussianSupportFwhm * fwhm_nm, peak_nm + kGaussianSupportFwhm * fwhm_nm};
  return {wavelength_nm.front(), wavelength_nm.back()};
}

double LedSpectrum::fwhm_estimate_nm() const {
  if (model == "gaussian") return fwhm_nm;
  const double peak = *std::max_element(relative_power.begin(), relative_power.end());
  double first = wavelength_nm.back(), last = wavelength_nm.front();
  // The outermost half-maximum crossings, linear between the table's points.
  for (std::size_t i = 0; i + 1 < wavelength_nm.size(); ++i) {
    const double a = relative_power[i] - peak / 2, b = relative_power[i + 1] - peak / 2;
    if ((a < 0) != (b < 0) || a == 0) {
      const double x = a == b ? wavelength_nm[i]
                              : wavelength_nm[i] + (wavelength_nm[i + 1] - wavelength_nm[i]) * (a / (a - b));
      first = std::min(first, x);
      last = std::max(last, x);
    }
  }
  if (last <= first) return wavelength_nm.back() - wavelength_nm.front();
  return last - first;
}

double LedSpectrum::centroid_nm() const {
  const auto [m0, m1] = moments(*this);
  return m1 / m0;
}

void LedSpectrum::validate(const std::string& where, const std::string& prefix) const {
  if (model == "gaussian") {
    if (!(peak_nm > 0 && std::isfinite(peak_nm)))
      json_field_error(where, prefix + "peak_nm",
                       nlohmann::json(peak_nm).dump() + ": must be finite and > 0");
    if (!(fwhm_nm > 0 && std::isfinite(fwhm_nm) && fwhm_nm < peak_nm))
      json_field_error(where, prefix + "fwhm_nm",
                       nlohmann::json(fwhm_nm).dump() + ": must be > 0 and below the peak wavelength");
    return;
  }
  if (model != "table")
    json_field_error(where, prefix + "model", "'" + model + "': expected \"gaussian\" or \"table\"");
  if (wavelength_nm.size() < 2)
    json_field_error(where, prefix + "wavelength_nm", "a table needs at least 2 wavelengths");
  if (relative_power.size() != wavelength_nm.size())
    json_field_error(where, prefix + "relative_power",
                     std::to_string(relative_power.size()) + " values for " +
                         std::to_string(wavelength_nm.size()) + " wavelengths");
  bool any = false;
  for (std::size_t i = 0; i < wavelength_nm.size(); ++i) {
    const std::string at = std::string(1, '[').append(std::to_string(i)).append("]");
    if (!(wavelength_nm[i] > 0 && std::isfinite(wavelength_nm[i])))
      json_field_error(where, prefix + "wavelength_nm" + at, "must be finite and > 0");
    if (i > 0 && !(wavelength_nm[i] > wavelength_nm[i - 1]))
      json_field_error(where, prefix + "wavelength_nm" + at,
                       nlohmann::json(wavelength_nm[i]).dump() + " nm does not follow " +
                           nlohmann::json(wavelength_nm[i - 1]).dump() + " nm (wavelengths must increase)");
    if (!(relative_power[i] >= 0 && std::isfinite(relative_power[i])))
      json_field_error(where, prefix + "relative_power" + at,
                       nlohmann::json(relative_power[i]).dump() + ": must be finite and >= 0");
    any = any || relative_power[i] > 0;
  }
  if (!any) json_field_error(where, prefix + "relative_power", "all zero: the LED emits nothing");
}

BandQuadrature band_quadrature(const LedSpectrum& led, const std::vector<double>& knots_nm) {
  const auto [lo, hi] = led.support_nm();
  const double step = led.model == "gaussian" ? led.fwhm_nm / 10 : std::min(1.0, led.fwhm_estimate_nm() / 10);
  // Breakpoints: the support's ends, the knots inside it and a table's own points; composite
  // Simpson on each piece (S·f is smooth between breakpoints when f is linear there).
  std::vector<double> cuts = {lo, hi};
  for (double k : knots_nm)
    if (k > lo && k < hi) cuts.push_back(k);
  if (led.model == "table")
    for (double k : led.wavelength_nm) cuts.push_back(k);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  std::vector<double> x, w;
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const double a = cuts[c], b = cuts[c + 1];
    const int panels = 2 * std::max(1, static_cast<int>(std::ceil((b - a) / (2 * step))));
    const double h = (b - a) / panels;
    for (int i = 0; i <= panels; ++i) {
      const double wi = h / 3 * ((i == 0 || i == panels) ? 1.0 : (i % 2 ? 4.0 : 2.0));
      if (i == 0 && !x.empty()) {  // shared with the previous piece's last node
        w.back() += wi;
        continue;
      }
      x.push_back(i == panels ? b : a + h * i);
      w.push_back(wi);
    }
  }
  BandQuadrature q;
  double sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    w[i] *= led.relative_power_at(x[i]);
    sum += w[i];
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (w[i] <= 0) continue;
    q.nodes_nm.push_back(x[i]);
    q.weights.push_back(w[i] / sum);
  }
  return q;
}

nlohmann::json to_json(const LedSpectrum& s) {
  nlohmann::json j = {{"part", s.part}, {"source", s.source}, {"model", s.model}};
  if (s.model == "gaussian") {
    j["peak_nm"] = s.peak_nm;
    j["fwhm_nm"] = s.fwhm_nm;
  } else {
    j["wavelength_nm"] = s.wavelength_nm;
    j["relative_power"] = s.relative_power;
  }
  return j;
}

LedSpectrum led_spectrum_from_json(const JsonField& j) {
  j.object();
  LedSpectrum s;
  s.part = j.text_or("part", s.part);
  s.source = j.text_or("source", s.source);
  s.model = j.text_or("model", s.model);
  if (s.model == "gaussian") {
    s.peak_nm = j["peak_nm"].number();
    s.fwhm_nm = j["fwhm_nm"].number();
  } else if (s.model == "table") {
    s.wavelength_nm = j["wavelength_nm"].numbers();
    s.relative_power = j["relative_power"].numbers();
  }
  s.validate(j.file(), j.path().empty() ? "" : j.path() + ".");
  return s;
}

}  // namespace appfab::camera
