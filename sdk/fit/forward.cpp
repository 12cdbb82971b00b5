// BandTarget preparation and the appearance distance F of eq. 3.7 / E of eq. 3.9.
#include "appfab/fit/forward.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace appfab::fit {
namespace {
constexpr double kEtaMatch = 1e-9;
}

ForwardModel ForwardModel::at_eta(double eta) {
  require(std::isfinite(eta) && eta > 1 && eta <= 3, "eta", eta, "must be in (1, 3]");
  ForwardModel m;
  m.rho_table = &optics::RhoTable::for_eta(eta);
  m.eta = eta;
  return m;
}

void ForwardModel::validate() const {
  require(rho_table != nullptr, "ForwardModel.rho_table: null");
  require(std::isfinite(eta) && eta > 1 && eta <= 3, "eta", eta, "must be in (1, 3]");
  if (!(std::abs(rho_table->eta() - eta) <= kEtaMatch)) {
    std::ostringstream os;
    os << "ForwardModel: eta = " << eta << " but its rho table is for eta = " << rho_table->eta()
       << " (take the model from ForwardModel::at_eta)";
    throw Error(ErrorCode::kInvalidArgument, os.str());
  }
  require(std::isfinite(rho_weight) && rho_weight > 0, "rho_weight", rho_weight,
          "must be a finite number > 0");
}

void ForwardModel::check_measurement(const Measurement& m, const std::string& what) const {
  if (!(std::abs(m.eta - eta) <= kEtaMatch)) {
    std::ostringstream os;
    os << what << ": eta = " << m.eta << " differs from the forward model's eta = " << eta
       << " (one model fits samples of one refractive index)";
    throw Error(ErrorCode::kInvalidArgument, os.str());
  }
}

BandTarget make_band_target(const Measurement& m, std::size_t band, std::array<double, 2> range_mm,
                            const std::string& what, int max_samples) {
  require(band < m.bands.size(), what + ": band index out of range");
  const BandMeasurement& b = m.bands[band];
  BandTarget t;
  t.centre_nm = b.centre_nm;
  t.thickness_mm = m.thickness_mm;
  t.source_radius_mm = 0.5 * m.fibre_diameter_mm;
  t.rho = b.rho;
  t.range_mm = range_mm;
  if (b.r_mm.empty()) return t;
  t.rho_sigma = b.rho_sigma;
  std::vector<double> r, y, sy;
  for (std::size_t i = 0; i < b.r_mm.size(); ++i) {
    if (b.r_mm[i] < range_mm[0] - 1e-12 || b.r_mm[i] > range_mm[1] + 1e-12) continue;
    if (!(b.profile[i] > 0)) continue;
    r.push_back(b.r_mm[i]);
    y.push_back(b.profile[i]);
    sy.push_back(b.profile_sigma[i]);
  }
  // More than max_samples: keep every k-th sample (and the last), a coarser quadrature of eq. 3.9's
  // integral on the measured radii (the cost of every evaluation is proportional to the count).
  require(max_samples == 0 || max_samples >= 3, "max_samples", max_samples, "must be 0 or >= 3");
  if (max_samples > 0 && r.size() > static_cast<std::size_t>(max_samples)) {
    const std::size_t k = (r.size() + max_samples - 2) / (max_samples - 1);
    std::vector<double> rb, yb, sb;
    for (std::size_t i = 0; i < r.size(); i += k) rb.push_back(r[i]), yb.push_back(y[i]), sb.push_back(sy[i]);
    if (rb.back() != r.back()) rb.push_back(r.back()), yb.push_back(y.back()), sb.push_back(sy.back());
    r = std::move(rb);
    y = std::move(yb);
    sy = std::move(sb);
  }
  if (r.size() < 3) {
    std::ostringstream os;
    os << what << " band " << band << " (" << b.centre_nm << " nm): only " << r.size()
       << " positive profile samples in the fit range [" << range_mm[0] << ", " << range_mm[1] << "] mm";
    throw Error(ErrorCode::kInvalidArgument, os.str());
  }
  // Trapezoid weights over [r.front(), r.back()], normalised by the length (eq. 3.9's 1/(r1 − r0)).
  const std::size_t n = r.size();
  const double length = r.back() - r.front();
  t.weight.assign(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = 0.5 * (r[i + 1] - r[i]) / length;
    t.weight[i] += h;
    t.weight[i + 1] += h;
  }
  double mu = 0.0;
  for (std::size_t i = 0; i < n; ++i) mu += t.weight[i] * y[i];
  t.r_mm = r;
  t.source_radius_mm = 0.5 * m.fibre_diameter_mm;
  if (t.source_radius_mm > 0) t.disk = optics::detail::disk_quadrature(t.r_mm, t.source_radius_mm);
  t.target_cbrt.resize(n);
  t.target_cbrt_sigma.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    t.target_cbrt[i] = std::cbrt(y[i] / mu);
    t.target_cbrt_sigma[i] = t.target_cbrt[i] * sy[i] / (3 * y[i]);  // d(y^(1/3)) = y^(1/3) dy / (3y)
  }
  return t;
}

Distance appearance_distance(const ForwardModel& model, const BandTarget& target, double albedo,
                             double sigma_t_per_mm) {
  model.validate();
  std::vector<double> res(target.num_residuals());
  appearance_residuals(model, target, albedo, sigma_t_per_mm, res.data());
  Distance d;
  d.rho = res.back() * res.back() / model.rho_weight;
  for (std::size_t i = 0; i + 1 < res.size(); ++i) d.shape += res[i] * res[i];
  d.total = d.rho + d.shape;
  return d;
}

}  // namespace appfab::fit
