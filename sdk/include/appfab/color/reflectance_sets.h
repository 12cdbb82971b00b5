// Shipped reflectance sets (data/color/, converted once from Debian's psychtoolbox-3-common by
// scripts/convert-psychtoolbox-spectra; MIT/Expat licence): the training and test spectra of the
// spectral reconstruction (reconstruction.h, docs/colour.md).
//
// Contract
//   reflectance_set(name): "munsell" (462 Munsell chips, Nickerson; 400–700 nm every 5 nm) or
//   "vrhel" (170 surfaces, Vrhel et al. 1994; 390–730 nm every 2 nm), each resampled (linear
//   interpolation, Spectrum::at) onto grid_nm and returned as grid × n; loaded once per process.
//   Error(kInvalidArgument) naming the value for an unknown name; Error(kFormat/kIo) naming the file.
//   default_reconstructor(responses): trained on all Munsell spectra with the default options —
//   what the colour of a recipe uses when the caller gives nothing better (§3.10: train on the
//   lab's own materials where possible).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <string_view>
#include <vector>

#include "appfab/color/band_responses.h"
#include "appfab/color/reconstruction.h"

namespace appfab::color {

std::vector<std::string> reflectance_set_names();  // {"munsell", "vrhel"}
Eigen::MatrixXd reflectance_set(std::string_view name,
                                const std::vector<double>& grid_nm = reflectance_grid_nm());
Reconstructor default_reconstructor(const BandResponses& responses);

}  // namespace appfab::color
