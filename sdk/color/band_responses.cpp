#include "appfab/color/band_responses.h"

#include <cmath>
#include <sstream>

#include "appfab/core/error.h"

namespace appfab::color {

const std::vector<double>& reflectance_grid_nm() {
  static const std::vector<double> g =
      wavelength_grid(kReflectanceGridLoNm, kReflectanceGridHiNm, kReflectanceGridStepNm);
  return g;
}

void BandResponses::validate() const {
  const auto nb = Eigen::Index(band_centres_nm.size()), nw = Eigen::Index(wavelengths_nm.size());
  if (nb < 1) throw Error(ErrorCode::kInvalidArgument, "band_centres_nm: no bands");
  validate_spectrum(Spectrum{wavelengths_nm, std::vector<double>(wavelengths_nm.size(), 0.0)},
                    "wavelengths_nm", SpectrumRules{1e9, false, 2});
  if (H.rows() != nb || H.cols() != nw) {
    std::ostringstream o;
    o << "H: " << H.rows() << " x " << H.cols() << ", expected bands x wavelengths = " << nb << " x " << nw;
    throw Error(ErrorCode::kInvalidArgument, o.str());
  }
  for (Eigen::Index b = 0; b < nb; ++b) {
    require(std::isfinite(band_centres_nm[b]), "band_centres_nm[" + std::to_string(b) + "]",
            band_centres_nm[b], "must be finite");
    double sum = 0;
    for (Eigen::Index j = 0; j < nw; ++j) {
      const double h = H(b, j);
      if (!std::isfinite(h) || h < 0)
        throw Error(ErrorCode::kInvalidArgument, "H[" + std::to_string(b) + "] at " +
                                                     std::to_string(wavelengths_nm[j]) +
                                                     " nm: must be finite and >= 0");
      sum += h;
    }
    require(sum > 0, "H[" + std::to_string(b) + "] sum", sum, "a band must respond somewhere on the grid");
  }
}

namespace {
void normalise_rows(Eigen::MatrixXd& H) {
  for (Eigen::Index b = 0; b < H.rows(); ++b) {
    const double s = H.row(b).sum();
    if (s > 0) H.row(b) /= s;
  }
}
}  // namespace

BandResponses gaussian_band_responses(const std::vector<double>& centres, double fwhm_nm,
                                      const std::vector<double>& grid) {
  require(fwhm_nm > 0 && fwhm_nm <= 500, "fwhm_nm", fwhm_nm, "must be in (0, 500]");
  if (grid.empty()) throw Error(ErrorCode::kInvalidArgument, "wavelength grid: empty");
  for (std::size_t b = 0; b < centres.size(); ++b)
    require(centres[b] >= grid.front() && centres[b] <= grid.back(),
            "band_centres_nm[" + std::to_string(b) + "]", centres[b], "must lie inside the reflectance grid");
  BandResponses r;
  r.band_centres_nm = centres;
  r.wavelengths_nm = grid;
  r.H.resize(Eigen::Index(centres.size()), Eigen::Index(grid.size()));
  const double sigma = fwhm_nm / (2.0 * std::sqrt(2.0 * std::log(2.0)));  // FWHM = 2 √(2 ln 2) σ
  for (std::size_t b = 0; b < centres.size(); ++b)
    for (std::size_t j = 0; j < grid.size(); ++j) {
      const double t = (grid[j] - centres[b]) / sigma;
      r.H(Eigen::Index(b), Eigen::Index(j)) = std::exp(-0.5 * t * t);
    }
  normalise_rows(r.H);
  r.validate();
  return r;
}

BandResponses band_responses_from_spectra(const std::vector<double>& centres,
                                          const std::vector<Spectrum>& sens,
                                          const std::vector<double>& grid) {
  if (sens.size() != centres.size())
    throw Error(ErrorCode::kInvalidArgument, std::to_string(sens.size()) + " band spectra for " +
                                                 std::to_string(centres.size()) + " band centres");
  BandResponses r;
  r.band_centres_nm = centres;
  r.wavelengths_nm = grid;
  r.H.resize(Eigen::Index(centres.size()), Eigen::Index(grid.size()));
  for (std::size_t b = 0; b < sens.size(); ++b) {
    validate_spectrum(sens[b], "band " + std::to_string(b) + " spectrum", SpectrumRules{1e9, true, 2});
    for (std::size_t j = 0; j < grid.size(); ++j) {
      const bool inside =
          grid[j] >= sens[b].wavelengths_nm.front() && grid[j] <= sens[b].wavelengths_nm.back();
      r.H(Eigen::Index(b), Eigen::Index(j)) = inside ? sens[b].at(grid[j]) : 0.0;
    }
  }
  normalise_rows(r.H);
  r.validate();
  return r;
}

}  // namespace appfab::color
