// Spectra, the CIE data files, Planck's law and the errors for bad inputs.
#include "appfab/color/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>

#include "appfab/color/cie.h"
#include "appfab/core/error.h"

namespace appfab::color {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Spectrum, InterpolatesLinearlyAndHoldsTheEnds) {
  const Spectrum s{{400, 410, 420}, {0.1, 0.3, 0.2}};
  EXPECT_DOUBLE_EQ(s.at(405), 0.2);
  EXPECT_DOUBLE_EQ(s.at(415), 0.25);
  EXPECT_DOUBLE_EQ(s.at(380), 0.1);
  EXPECT_DOUBLE_EQ(s.at(700), 0.2);
}

TEST(SpectrumErrors, AGapNamesTheFileColumnAndWavelength) {
  const std::string csv = "# test\nwavelength_nm,r\n400,0.1\n410,0.2\n430,0.3\n";
  const std::string m = message_of([&] { parse_spectrum_table(csv, "R.csv"); });
  EXPECT_NE(m.find("'R.csv' column 'r'"), std::string::npos) << m;
  EXPECT_NE(m.find("430 nm follows 410 nm: a gap of 20 nm exceeds 10 nm"), std::string::npos) << m;
}

TEST(SpectrumErrors, NegativeValuesAreNamed) {
  const std::string m =
      message_of([] { parse_spectrum_table("wavelength_nm,r\n400,0.1\n405,-0.2\n", "N.csv"); });
  EXPECT_NE(m.find("'N.csv' column 'r': value at 405 nm = -0.2: negative"), std::string::npos) << m;
}

TEST(SpectrumErrors, UnsortedWavelengthsAreNamed) {
  const std::string m =
      message_of([] { parse_spectrum_table("wavelength_nm,r\n400,0.1\n410,0.2\n405,0.3\n", "U.csv"); });
  EXPECT_NE(m.find("405 nm follows 410 nm: wavelengths must be strictly ascending"), std::string::npos) << m;
  const std::string dup =
      message_of([] { parse_spectrum_table("wavelength_nm,r\n400,0.1\n400,0.2\n", "D.csv"); });
  EXPECT_NE(dup.find("strictly ascending"), std::string::npos) << dup;
}

TEST(SpectrumErrors, MalformedCellsNameLineAndField) {
  const std::string nan = message_of([] { parse_spectrum_table("wavelength_nm,r\n400,nan\n", "X.csv"); });
  EXPECT_NE(nan.find("'X.csv' line 2: field 'r' = 'nan': not a finite number"), std::string::npos) << nan;
  const std::string extra =
      message_of([] { parse_spectrum_table("wavelength_nm,r\n400,0.1,0.2\n", "X.csv"); });
  EXPECT_NE(extra.find("'X.csv' line 2: 3 fields, the header has 2"), std::string::npos) << extra;
  const std::string header = message_of([] { parse_spectrum_table("lambda,r\n400,0.1\n", "X.csv"); });
  EXPECT_NE(header.find("header must be 'wavelength_nm"), std::string::npos) << header;
  EXPECT_THROW(read_spectrum_table("/nonexistent/spectrum.csv"), Error);
}

TEST(CieData, TablesLoadWithTheirProvenance) {
  const auto& cmf = cie1931_2deg();
  ASSERT_EQ(cmf.wavelengths_nm.size(), 471u);
  // CIE 1931 ȳ(555) = 1.000 and x̄(600) = 1.0622 (the CIE 1931 table, 1 nm).
  EXPECT_NEAR(cmf.y[555 - 360], 1.0, 1e-4);
  EXPECT_NEAR(cmf.x[600 - 360], 1.0622, 1e-4);
  EXPECT_NEAR(cie_d65().at(560), 100.0, 1e-9);
  EXPECT_NEAR(cie_a().at(560), 100.0, 1e-9);
}

TEST(Planck, ReproducesCieIlluminantAAtEveryNanometre) {
  // CIE 15:2004 defines A by Planck's law with c2 = 1.435e-2 m·K at 2848 K; with the c2 = 1.4388e-2
  // used here the same c2/T is T = 2848 · 1.4388 / 1.435. The table prints 6 significant digits (rounding up
  // to 5e-6 relative).
  const double t = 2848.0 * 1.4388 / 1.435;
  const Spectrum& a = cie_a();
  const Spectrum p = planck_illuminant(t, a.wavelengths_nm);
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_NEAR(p.values[i] / a.values[i], 1.0, 1e-5) << a.wavelengths_nm[i] << " nm";
}

TEST(Planck, PeakFollowsWiensDisplacementLaw) {
  // λmax T = c2 / 4.965114231744276 (the root of x = 5 (1 − e^−x)) = 2.897 8e-3 m·K.
  const double T = 5000.0, expected_nm = kPlanckC2MK / 4.965114231744276 / T * 1e9;
  double best = 0, best_nm = 0;
  for (double nm = 500; nm <= 650; nm += 0.01) {
    const double v = planck_radiance(nm, T);
    if (v > best) best = v, best_nm = nm;
  }
  EXPECT_NEAR(best_nm, expected_nm, 0.02);
  EXPECT_NEAR(expected_nm, 579.56, 0.01);
}

TEST(IlluminantErrors, UnknownNameAndBadTemperatureAreNamed) {
  const std::string unknown = message_of([] { illuminant("D50x"); });
  EXPECT_NE(unknown.find("illuminant = 'D50x': unknown (known: D65, A, E, planck:<kelvin>)"),
            std::string::npos)
      << unknown;
  const std::string zero = message_of([] { illuminant("planck:0"); });
  EXPECT_NE(zero.find("temperature_k = 0: must be > 0"), std::string::npos) << zero;
  const std::string neg = message_of([] { planck_illuminant(-5, {500}); });
  EXPECT_NE(neg.find("temperature_k = -5: must be > 0"), std::string::npos) << neg;
  const std::string text = message_of([] { illuminant("planck:warm"); });
  EXPECT_NE(text.find("illuminant = 'planck:warm'"), std::string::npos) << text;
  EXPECT_THROW(illuminant("planck:nan"), Error);
  EXPECT_THROW(illuminant("planck:"), Error);
  EXPECT_NO_THROW(illuminant("planck:4700K"));
  EXPECT_NO_THROW(illuminant("d65"));
}

}  // namespace
}  // namespace appfab::color
