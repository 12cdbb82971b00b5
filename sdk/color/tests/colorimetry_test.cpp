// XYZ, xyY, CIELAB, sRGB and Bradford against published values (CIE 15:2004, IEC 61966-2-1,
// Lindbloom's Bradford matrices), and exact round trips.
#include "appfab/color/colorimetry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "appfab/color/adaptation.h"
#include "appfab/color/cie.h"
#include "appfab/color/srgb.h"
#include "appfab/core/error.h"

namespace appfab::color {
namespace {

TEST(Whites, D65AndAFromTheCieTablesMatchCie15) {
  // CIE 15:2004, colorimetric data of the CIE illuminants (2° observer): D65 x 0.31272 y 0.32903, X 95.047 Z
  // 108.883; A x 0.44757 y 0.40745, X 109.850 Z 35.585. Chromaticities to 2e-5: the table's 5 decimals and
  // CIE 15's summation at 5 nm over 380–780 nm against ours at 1 nm over 360–830 nm.
  const Xyz d65 = white_point(illuminant("D65")), a = white_point(illuminant("A"));
  EXPECT_NEAR(d65.Y, 100.0, 1e-9);
  EXPECT_NEAR(d65.X, 95.047, 0.002);
  EXPECT_NEAR(d65.Z, 108.883, 0.002);
  EXPECT_NEAR(to_xyy(d65).x, 0.31272, 2e-5);
  EXPECT_NEAR(to_xyy(d65).y, 0.32903, 2e-5);
  EXPECT_NEAR(a.X, 109.850, 0.002);
  EXPECT_NEAR(a.Z, 35.585, 0.002);
  EXPECT_NEAR(to_xyy(a).x, 0.44757, 2e-5);
  EXPECT_NEAR(to_xyy(a).y, 0.40745, 2e-5);
  // E: x = y = 1/3 (the CMFs have equal areas).
  EXPECT_NEAR(to_xyy(white_point(illuminant("E"))).x, 1.0 / 3.0, 1e-4);
}

TEST(Lab, WhiteIsL100AndMidGreyIsL50) {
  const Xyz w{95.047, 100.0, 108.883};
  const Lab l = xyz_to_lab(w, w);
  EXPECT_NEAR(l.L, 100.0, 1e-12);
  EXPECT_NEAR(l.a, 0.0, 1e-12);
  EXPECT_NEAR(l.b, 0.0, 1e-12);
  // L* = 50 at Y/Yn = (66/116)³ (the CIELAB definition, CIE 15:2004).
  const double t = std::pow(66.0 / 116.0, 3);
  EXPECT_NEAR(xyz_to_lab({w.X * t, w.Y * t, w.Z * t}, w).L, 50.0, 1e-12);
  // Below the cube-root branch: L* = κ Y/Yn = 903.2963 Y/Yn.
  EXPECT_NEAR(xyz_to_lab({0.5, 0.5, 0.5}, w).L, 903.2962962962963 * 0.005, 1e-12);
}

TEST(Lab, RoundTripsToXyzExactly) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.2);
  const Xyz w = white_point(illuminant("D65"));
  for (int i = 0; i < 2000; ++i) {
    const Xyz c{u(rng) * w.X * (i % 7 == 0 ? 0.005 : 1.0), u(rng) * w.Y * (i % 5 == 0 ? 0.005 : 1.0),
                u(rng) * w.Z};
    const Xyz back = lab_to_xyz(xyz_to_lab(c, w), w);
    EXPECT_NEAR(back.X, c.X, 1e-9);
    EXPECT_NEAR(back.Y, c.Y, 1e-9);
    EXPECT_NEAR(back.Z, c.Z, 1e-9);
  }
}

TEST(Lab, SrgbPrimariesMatchPublishedValues) {
  // Lindbloom's CIE calculator (brucelindbloom.com; the values most implementations test against):
  // sRGB red, green, blue in CIELAB with the D65 white (95.047, 100, 108.883): (53.2408, 80.0925,
  // 67.2032), (87.7347, −86.1827, 83.1793), (32.2970, 79.1875, −107.8602). Lindbloom's RGB→XYZ
  // matrix has 7 decimals, IEC 61966-2-1's 4: the two differ by up to 0.017 (red a*), within 0.02.
  const Xyz w{95.047, 100.0, 108.883};
  const Lab r = xyz_to_lab(srgb_to_xyz({1, 0, 0}), w), g = xyz_to_lab(srgb_to_xyz({0, 1, 0}), w),
            b = xyz_to_lab(srgb_to_xyz({0, 0, 1}), w);
  EXPECT_NEAR(r.L, 53.2408, 0.02);
  EXPECT_NEAR(r.a, 80.0925, 0.02);
  EXPECT_NEAR(r.b, 67.2032, 0.02);
  EXPECT_NEAR(g.L, 87.7347, 0.02);
  EXPECT_NEAR(g.a, -86.1827, 0.02);
  EXPECT_NEAR(g.b, 83.1793, 0.02);
  EXPECT_NEAR(b.L, 32.2970, 0.02);
  EXPECT_NEAR(b.a, 79.1875, 0.02);
  EXPECT_NEAR(b.b, -107.8602, 0.02);
}

TEST(Xyy, RoundTripsAndRejectsBlack) {
  const Xyz c{41.24, 21.26, 1.93};
  const Xyz back = to_xyz(to_xyy(c));
  EXPECT_NEAR(back.X, c.X, 1e-12);
  EXPECT_NEAR(back.Z, c.Z, 1e-12);
  EXPECT_THROW(to_xyy({0, 0, 0}), Error);
  EXPECT_THROW(to_xyz(Xyy{0.3, 0.0, 10}), Error);
}

TEST(Srgb, PrimariesAndWhiteAreThoseOfIec61966) {
  // IEC 61966-2-1: primaries x,y R 0.64 0.33, G 0.30 0.60, B 0.15 0.06; white D65 0.3127 0.3290;
  // the RGB→XYZ matrix columns are the primaries' XYZ.
  const Xyy r = to_xyy(srgb_to_xyz({1, 0, 0})), g = to_xyy(srgb_to_xyz({0, 1, 0})),
            b = to_xyy(srgb_to_xyz({0, 0, 1}));
  EXPECT_NEAR(r.x, 0.64, 1e-4);
  EXPECT_NEAR(r.y, 0.33, 1e-4);
  EXPECT_NEAR(g.x, 0.30, 1e-4);
  EXPECT_NEAR(g.y, 0.60, 1e-4);
  EXPECT_NEAR(b.x, 0.15, 1e-4);
  EXPECT_NEAR(b.y, 0.06, 1e-4);
  EXPECT_NEAR(r.Y, 21.26, 1e-9);
  const Xyy w = to_xyy(srgb_to_xyz({1, 1, 1}));
  EXPECT_NEAR(w.x, 0.3127, 1e-4);
  EXPECT_NEAR(w.y, 0.3290, 1e-4);
  EXPECT_NEAR(w.Y, 100.0, 1e-9);
  // The standard's printed inverse (XYZ → RGB) agrees with the exact inverse to its 4 decimals.
  const Rgb red = xyz_to_linear_srgb({100.0, 0.0, 0.0});
  EXPECT_NEAR(red.r, 3.2406, 2e-4);
  EXPECT_NEAR(red.g, -0.9689, 2e-4);
  EXPECT_NEAR(red.b, 0.0557, 2e-4);
}

TEST(Srgb, TransferFunctionPublishedValues) {
  // IEC 61966-2-1 transfer function: the two branches meet at 0.0031308 ↔ 0.04045.
  EXPECT_NEAR(srgb_encode(0.0031308), 0.040449936, 1e-8);
  EXPECT_NEAR(srgb_decode(0.04045), 0.0031308, 1e-7);
  EXPECT_NEAR(srgb_decode(0.5), 0.214041140, 1e-9);
  EXPECT_DOUBLE_EQ(srgb_encode(1.0), 1.0);
  EXPECT_DOUBLE_EQ(srgb_encode(0.0), 0.0);
}

TEST(Srgb, RoundTripsExactlyInGamut) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Rgb c{u(rng), u(rng), u(rng)};
    const SrgbColour s = xyz_to_srgb(srgb_to_xyz(c));
    EXPECT_FALSE(s.clipped);
    EXPECT_NEAR(s.encoded.r, c.r, 1e-9);
    EXPECT_NEAR(s.encoded.g, c.g, 1e-9);
    EXPECT_NEAR(s.encoded.b, c.b, 1e-9);
  }
}

TEST(Srgb, GamutClippingIsReported) {
  // A monochromatic 520 nm reflector under D65 lies far outside sRGB (negative red).
  const auto grid = wavelength_grid(360, 830, 1);
  Spectrum narrow{grid, std::vector<double>(grid.size(), 0.0)};
  for (std::size_t i = 0; i < grid.size(); ++i)
    if (std::abs(grid[i] - 520) <= 5) narrow.values[i] = 1.0;
  const Spectrum d65 = illuminant("D65");
  const SrgbColour s = xyz_to_srgb(reflectance_xyz(narrow, d65), white_point(d65));
  EXPECT_TRUE(s.clipped);
  EXPECT_LT(s.linear.r, 0.0);
  EXPECT_GT(s.excess, 0.01);
  EXPECT_GE(s.encoded.r, 0.0);
  // A grey is in gamut: not clipped, excess 0.
  const SrgbColour g = xyz_to_srgb(Xyz{0.5 * 95.05, 50.0, 0.5 * 108.90});
  EXPECT_FALSE(g.clipped);
  EXPECT_EQ(g.excess, 0.0);
  EXPECT_EQ(g.rgb8[0], g.rgb8[2]);
  EXPECT_THROW(xyz_to_srgb(Xyz{std::nan(""), 1, 1}), Error);
}

TEST(Bradford, InverseOfAMatrixTimesTheMatrixIsTheIdentity) {
  const Matrix3 m{{{0.8951, 0.2664, -0.1614}, {-0.7502, 1.7135, 0.0367}, {0.0389, -0.0685, 1.0296}}};
  const Matrix3 mi = inverse(m);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += m[i][k] * mi[k][j];
      EXPECT_NEAR(s, i == j ? 1.0 : 0.0, 1e-14) << i << j;
    }
}

TEST(Bradford, MatchesLindbloomsD50ToD65Matrix) {
  // Lindbloom, "Chromatic Adaptation" (brucelindbloom.com), Bradford D50 → D65 with the whites
  // D50 (0.96422, 1, 0.82521) and D65 (0.95047, 1, 1.08883), printed to 7 decimals.
  const Matrix3 m = bradford_matrix({96.422, 100, 82.521}, {95.047, 100, 108.883});
  const double expected[3][3] = {{0.9555766, -0.0230393, 0.0631636},
                                 {-0.0282895, 1.0099416, 0.0210077},
                                 {0.0122982, -0.0204830, 1.3299098}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(m[i][j], expected[i][j], 5e-7) << i << "," << j;
}

TEST(Bradford, MapsTheSourceWhiteToTheDestinationAndInverts) {
  const Xyz a = white_point(illuminant("A")), d65 = white_point(illuminant("D65"));
  const Xyz w = bradford_adapt(a, a, d65);
  EXPECT_NEAR(w.X, d65.X, 1e-9);
  EXPECT_NEAR(w.Y, d65.Y, 1e-9);
  EXPECT_NEAR(w.Z, d65.Z, 1e-9);
  const Xyz c{30, 25, 10};
  const Xyz back = bradford_adapt(bradford_adapt(c, a, d65), d65, a);
  EXPECT_NEAR(back.X, c.X, 1e-9);
  EXPECT_NEAR(back.Z, c.Z, 1e-9);
  EXPECT_THROW(bradford_matrix({0, 0, 0}, d65), Error);
}

TEST(TristimulusWeights, EqualTheDirectSumOfTheInterpolatedSpectrum) {
  const auto grid = wavelength_grid(400, 700, 10);
  std::vector<double> r(grid.size());
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = 0.2 + 0.6 * std::exp(-std::pow((grid[i] - 600) / 40, 2));
  for (const char* name : {"D65", "A", "planck:4700"}) {
    const Spectrum ill = illuminant(name);
    const TristimulusWeights w = tristimulus_weights(ill, grid);
    const Xyz direct = reflectance_xyz(Spectrum{grid, r}, ill), fast = w.xyz(r);
    EXPECT_NEAR(fast.X, direct.X, 1e-10) << name;
    EXPECT_NEAR(fast.Y, direct.Y, 1e-10) << name;
    EXPECT_NEAR(fast.Z, direct.Z, 1e-10) << name;
    EXPECT_NEAR(w.white.Y, 100.0, 1e-10) << name;
  }
  const TristimulusWeights w = tristimulus_weights(illuminant("D65"), grid);
  EXPECT_THROW(w.xyz(std::vector<double>(3, 0.5)), Error);
}

}  // namespace
}  // namespace appfab::color
