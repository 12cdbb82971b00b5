// Colour differences: CIE 1976 ΔE*ab, CIEDE2000 ΔE00 (CIE 142-2001, as implemented by Sharma, Wu &
// Dalal, "The CIEDE2000 color-difference formula: implementation notes, supplementary test data,
// and mathematical observations", Color Res. Appl. 30(1):21–30, 2005), and a metamerism index.
//
// Contract
//   ciede2000(lab1, lab2, kL, kC, kH) follows Sharma et al.'s implementation notes step by step (including
//   their hue-angle conventions for zero chroma, h' = 0, and the mean hue for |h1' − h2'| > 180°); it
//   reproduces all 34 pairs of their Table 1 to 1e-4 (sdk/color/tests/data/). It is symmetric.
//   Parametric factors kL, kC, kH > 0 (1 for reference conditions), else Error(kInvalidArgument).
//
//   metamerism_index(r1, r2, reference, test): the CIE 15:2004 special metamerism index for
//   a change in illuminant, measured in ΔE00: the two reflectances' colours under the test
//   illuminant, after the second's XYZ under the test illuminant are scaled per component by
//   X1/X2, Y1/Y2, Z1/Z2 under the reference illuminant (a multiplicative correction for a
//   pair that does not match exactly under the reference), compared with ciede2000 in the test
//   illuminant's Lab. The report also gives ΔE00 under each illuminant uncorrected. Both weight sets
//   must share the reflectance grid (Error(kInvalidArgument) otherwise), reflectances have that size.
#pragma once

#include <vector>

#include "appfab/color/colorimetry.h"

namespace appfab::color {

double delta_e_ab(const Lab& lab1, const Lab& lab2);
double ciede2000(const Lab& lab1, const Lab& lab2, double kL = 1.0, double kC = 1.0, double kH = 1.0);

struct MetamerismReport {
  double delta_e00_reference = 0.0;  // ΔE00 under the reference illuminant
  double delta_e00_test = 0.0;       // ΔE00 under the test illuminant, uncorrected
  double index = 0.0;                // CIE 15 special index (corrected), in ΔE00
};

MetamerismReport metamerism_index(const std::vector<double>& reflectance1,
                                  const std::vector<double>& reflectance2,
                                  const TristimulusWeights& reference, const TristimulusWeights& test);

}  // namespace appfab::color
