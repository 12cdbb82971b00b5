// Colorimetry: CIE XYZ of a reflectance under an illuminant (CIE 15:2004), xyY, and CIELAB
// (CIE 15:2004).
//
// Contract
//   Tristimulus values are relative: the perfect reflecting diffuser has Y = 100 under the
//   illuminant in use (k = 100 / Σ S ȳ Δλ, CIE 15:2004), so Lab's white is that Xyz.
//   Sums run over 360–830 nm every 1 nm (CIE 15:2004's recommended range and step, the CMF table's); a
//   reflectance sampled on a coarser or shorter grid is interpolated linearly and its end values are
//   held outside its range (CIE 15:2004's extrapolation of truncated data).
//   TristimulusWeights folds that sum, the illuminant and the interpolation into one 3 × n matrix for
//   a reflectance grid of n wavelengths: xyz(r) = W r exactly equals reflectance_xyz() of the
//   piecewise-linear spectrum through r. Build once, apply in ~3n multiply-adds.
//   xyz_to_lab / lab_to_xyz use the exact CIE constants ε = 216/24389, κ = 24389/27 (the same
//   function as CIE 15's (24/116)³ and 841/108 form); round trips agree to 1e-12 relative.
//   to_xyy(): x = X / (X+Y+Z), y = Y / (X+Y+Z); black (X+Y+Z <= 0) has no chromaticity and throws
//   Error(kInvalidArgument) ("xyz = (0, 0, 0): chromaticity undefined ..."); to_xyz(xyY) with y <= 0
//   likewise. xyz_to_lab / lab_to_xyz throw Error(kInvalidArgument) for a white that is not finite
//   and positive. Errors name the quantity and value.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "appfab/color/spectrum.h"

namespace appfab::color {

struct Xyz {
  double X = 0, Y = 0, Z = 0;
};
struct Xyy {
  double x = 0, y = 0, Y = 0;
};
struct Lab {
  double L = 0, a = 0, b = 0;
};

Xyy to_xyy(const Xyz& xyz);
Xyz to_xyz(const Xyy& xyy);
Lab xyz_to_lab(const Xyz& xyz, const Xyz& white);
Xyz lab_to_xyz(const Lab& lab, const Xyz& white);
// C*ab and h_ab (degrees in [0, 360)) of a Lab colour.
double chroma(const Lab& lab);
double hue_deg(const Lab& lab);

// XYZ of the perfect diffuser under `illuminant` (Y = 100).
Xyz white_point(const Spectrum& illuminant);
// XYZ of `reflectance` (factor, 0..1) under `illuminant`.
Xyz reflectance_xyz(const Spectrum& reflectance, const Spectrum& illuminant);

struct TristimulusWeights {
  std::vector<double> wavelengths_nm;  // the reflectance grid
  std::vector<double> wx, wy, wz;      // one weight per grid wavelength
  Xyz white;                           // of the illuminant (W · 1)

  Xyz xyz(const double* reflectance) const;
  Xyz xyz(const std::vector<double>& reflectance) const;  // Error(kInvalidArgument) on a wrong size
  Lab lab(const std::vector<double>& reflectance) const { return xyz_to_lab(xyz(reflectance), white); }
};

// Weights for reflectances sampled at grid_nm (ascending; validated like a spectrum) under illuminant.
TristimulusWeights tristimulus_weights(const Spectrum& illuminant, const std::vector<double>& grid_nm);

}  // namespace appfab::color
