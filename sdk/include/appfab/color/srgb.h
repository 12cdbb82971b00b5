// sRGB (IEC 61966-2-1:1999): linear RGB from XYZ under the sRGB white (D65), the sRGB transfer
// function, and gamut clipping that is reported, never hidden.
//
// Contract
//   XYZ are on the colorimetry scale (white Y = 100; colorimetry.h), divided by 100 on entry.
//   The RGB → XYZ matrix is the standard's [0.4124 0.3576 0.1805; 0.2126 0.7152 0.0722;
//   0.0193 0.1192 0.9505]; XYZ → RGB is its exact inverse (the standard prints that inverse to
//   4 decimals, 3.2406 −1.5372 −0.4986 / −0.9689 1.8758 0.0415 / 0.0557 −0.2040 1.0570, which agrees
//   to 2e-4), so srgb_to_xyz(xyz_to_srgb(c)) == c to 1e-12 for in-gamut colours.
//   kSrgbWhite is the matrix's white (RGB 1,1,1): X 95.05, Y 100, Z 108.90.
//   xyz_to_srgb(xyz, white): Bradford-adapts from `white` (the illuminant the XYZ were computed
//   under) to kSrgbWhite, then converts. The result holds the unclipped linear RGB, the encoded RGB
//   clipped to [0, 1] per channel, `clipped` (any channel outside [0, 1] by more than 1e-9) and
//   `excess`, the largest distance of a linear channel outside [0, 1] (0 in gamut) — a caller
//   shows an out-of-gamut colour as such. rgb8 is the encoded colour rounded to 0–255.
//   Non-finite XYZ: Error(kInvalidArgument) naming the value.
#pragma once

#include <array>
#include <cstdint>

#include "appfab/color/colorimetry.h"

namespace appfab::color {

struct Rgb {
  double r = 0, g = 0, b = 0;
};

inline constexpr Xyz kSrgbWhite{95.05, 100.0, 108.90};

// IEC 61966-2-1 transfer function (encoding / decoding one channel; linear in [0, 1]).
double srgb_encode(double linear);
double srgb_decode(double encoded);

struct SrgbColour {
  Rgb linear;   // unclipped linear RGB (may be < 0 or > 1 out of gamut)
  Rgb encoded;  // clipped to [0, 1], then encoded
  bool clipped = false;
  double excess = 0.0;  // max over channels of the distance outside [0, 1] (linear)
  std::array<std::uint8_t, 3> rgb8{0, 0, 0};
};

// XYZ relative to kSrgbWhite (no adaptation) to sRGB.
SrgbColour xyz_to_srgb(const Xyz& xyz);
// XYZ under an illuminant of white `white`, Bradford-adapted to kSrgbWhite first.
SrgbColour xyz_to_srgb(const Xyz& xyz, const Xyz& white);
// Encoded sRGB (any real values; decoded per channel, sign kept) to XYZ relative to kSrgbWhite.
Xyz srgb_to_xyz(const Rgb& encoded);
Rgb xyz_to_linear_srgb(const Xyz& xyz);
Xyz linear_srgb_to_xyz(const Rgb& linear);

}  // namespace appfab::color
