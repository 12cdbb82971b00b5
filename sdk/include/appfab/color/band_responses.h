// Band responses H: how the instrument's bands see a spectral reflectance. Row b of H holds band b's
// relative sensitivity (LED power × camera response) at each wavelength of a reflectance grid,
// normalised to sum 1, so a band value is H r — the reflectance a flat spectrum r would show in every band.
//
// Contract
//   band_centres_nm travel with H (docs/conventions.md, "Units"); wavelengths_nm is the reflectance
//   grid (ascending, uniform or not). validate() throws Error(kInvalidArgument) naming the field:
//   H must be bands × grid, finite, >= 0, every row with a positive sum.
//   gaussian_band_responses(centres, fwhm): the default when a device file gives no LED spectra —
//   Gaussians of full width at half maximum fwhm_nm (kDefaultBandFwhmNm = 20 nm, a narrow-band LED's
//   typical width) at each centre, sampled on the grid and normalised. fwhm_nm in (0, 500] and
//   centres inside the grid, else Error(kInvalidArgument) naming them.
//   from_spectra(centres, spectra, grid): each band's measured sensitivity spectrum sampled on the
//   grid (Spectrum::at, 0 outside its range) and normalised; for devices with LED spectra.
//   kReflectanceGridNm: 400–700 nm every 5 nm (61 samples), the range of the shipped training sets
//   (the Munsell set is zero outside it) and of the instrument's bands.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "appfab/color/spectrum.h"

namespace appfab::color {

inline constexpr double kDefaultBandFwhmNm = 20.0;
inline constexpr double kReflectanceGridLoNm = 400.0, kReflectanceGridHiNm = 700.0,
                        kReflectanceGridStepNm = 5.0;
// 400, 405, ..., 700 nm.
const std::vector<double>& reflectance_grid_nm();

struct BandResponses {
  std::vector<double> band_centres_nm;
  std::vector<double> wavelengths_nm;
  Eigen::MatrixXd H;  // bands × wavelengths

  std::size_t num_bands() const { return band_centres_nm.size(); }
  void validate() const;
  // Band values H r of a reflectance on the grid.
  Eigen::VectorXd apply(const Eigen::VectorXd& reflectance) const { return H * reflectance; }
};

BandResponses gaussian_band_responses(const std::vector<double>& band_centres_nm,
                                      double fwhm_nm = kDefaultBandFwhmNm,
                                      const std::vector<double>& grid_nm = reflectance_grid_nm());
BandResponses band_responses_from_spectra(const std::vector<double>& band_centres_nm,
                                          const std::vector<Spectrum>& sensitivities,
                                          const std::vector<double>& grid_nm = reflectance_grid_nm());

}  // namespace appfab::color
