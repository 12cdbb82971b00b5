// Band responses and spectral reconstruction (basis + least squares, Wiener).
#include "appfab/color/reconstruction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "appfab/color/band_colorimeter.h"
#include "appfab/color/cie.h"
#include "appfab/color/difference.h"
#include "appfab/color/reflectance_sets.h"
#include "appfab/core/error.h"

namespace appfab::color {
namespace {

const std::vector<double> kBands{450, 500, 550, 600, 650};

TEST(BandResponses, GaussiansHaveTheStatedWidthAndUnitSum) {
  const auto fine = wavelength_grid(400, 700, 0.5);
  const BandResponses h = gaussian_band_responses(kBands, 20.0, fine);
  for (Eigen::Index b = 0; b < h.H.rows(); ++b) {
    EXPECT_NEAR(h.H.row(b).sum(), 1.0, 1e-12);
    const double peak = h.H.row(b).maxCoeff();
    // Half maximum 10 nm either side of the centre (FWHM 20 nm): grid index of centre ± 10 nm.
    const auto at = [&](double nm) { return h.H(b, Eigen::Index(std::lround((nm - 400) / 0.5))); };
    EXPECT_NEAR(at(kBands[std::size_t(b)] + 10) / peak, 0.5, 1e-12);
    EXPECT_NEAR(at(kBands[std::size_t(b)] - 10) / peak, 0.5, 1e-12);
  }
  EXPECT_THROW(gaussian_band_responses(kBands, 0.0), Error);
  EXPECT_THROW(gaussian_band_responses({380}, 20.0), Error);
}

TEST(BandResponses, FromMeasuredSpectraNormalisesEachBand) {
  // Spectra shaped like the default Gaussians (any scale) give the default H.
  const auto& grid = reflectance_grid_nm();
  const BandResponses g = gaussian_band_responses(kBands);
  std::vector<Spectrum> spectra;
  for (Eigen::Index b = 0; b < g.H.rows(); ++b) {
    Spectrum s{grid, std::vector<double>(grid.size())};
    for (std::size_t j = 0; j < grid.size(); ++j) s.values[j] = 1e3 * double(b + 1) * g.H(b, Eigen::Index(j));
    spectra.push_back(s);
  }
  const BandResponses m = band_responses_from_spectra(kBands, spectra);
  EXPECT_LT((m.H - g.H).cwiseAbs().maxCoeff(), 1e-15);
  spectra[2].values[10] = -1.0;
  EXPECT_THROW(band_responses_from_spectra(kBands, spectra), Error);
  spectra.pop_back();
  EXPECT_THROW(band_responses_from_spectra(kBands, spectra), Error);
}

TEST(Reconstruction, ABasisVectorRoundTripsExactly) {
  const BandResponses h = gaussian_band_responses(kBands);
  const Reconstructor r = Reconstructor::train(h, reflectance_set("munsell"), {ReconstructionMethod::kBasis});
  ASSERT_EQ(r.basis().cols(), 5);
  EXPECT_GT(r.condition_number(), 1.0);
  EXPECT_LT(r.condition_number(), 1e3);  // stated in docs/colour.md
  for (Eigen::Index i = 0; i < r.basis().cols(); ++i) {
    const Eigen::VectorXd s = r.mean() + 0.1 * r.basis().col(i);
    const Eigen::VectorXd back = r.reconstruct(h.apply(s));
    EXPECT_LT((back - s).cwiseAbs().maxCoeff(), 1e-12) << "basis vector " << i;
  }
  // The mean spectrum too (zero coefficients).
  EXPECT_LT((r.reconstruct(h.apply(r.mean())) - r.mean()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Reconstruction, ReproducesTheBandValuesItWasGiven) {
  // With k = bands the basis estimate is consistent: H r̂ = v for any v.
  const BandResponses h = gaussian_band_responses(kBands);
  const Reconstructor r = Reconstructor::train(h, reflectance_set("munsell"), {});
  Eigen::VectorXd v(5);
  v << 0.2, 0.35, 0.5, 0.45, 0.3;
  EXPECT_LT((h.apply(r.reconstruct(v)) - v).cwiseAbs().maxCoeff(), 1e-12);
  double buf[61];
  r.reconstruct(v.data(), buf);
  EXPECT_NEAR(buf[30], r.reconstruct(v)(30), 1e-15);
}

TEST(Reconstruction, WienerApproachesTheDataAsNoiseVanishes) {
  // For σ² → 0 the Wiener estimate reproduces the band values (H K Hᵀ invertible).
  const BandResponses h = gaussian_band_responses(kBands);
  ReconstructionOptions o;
  o.method = ReconstructionMethod::kWiener;
  o.noise_variance = 1e-12;
  const Reconstructor w = Reconstructor::train(h, reflectance_set("munsell"), o);
  Eigen::VectorXd v(5);
  v << 0.2, 0.35, 0.5, 0.45, 0.3;
  EXPECT_LT((h.apply(w.reconstruct(v)) - v).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(w.condition_number(), 1.0);
  // More noise: the estimate is pulled towards the mean spectrum's band values.
  o.noise_variance = 1.0;
  const Reconstructor heavy = Reconstructor::train(h, reflectance_set("munsell"), o);
  const Eigen::VectorXd mean_bands = h.apply(heavy.mean());
  EXPECT_LT((h.apply(heavy.reconstruct(v)) - mean_bands).norm(), (v - mean_bands).norm());
}

TEST(Reconstruction, BadOptionsAndSizesAreNamed) {
  const BandResponses h = gaussian_band_responses(kBands);
  const Eigen::MatrixXd train = reflectance_set("munsell");
  ReconstructionOptions o;
  o.basis_size = 6;
  EXPECT_THROW(Reconstructor::train(h, train, o), Error);
  o.basis_size = -1;
  EXPECT_THROW(Reconstructor::train(h, train, o), Error);
  o = {};
  o.noise_variance = std::nan("");
  EXPECT_THROW(Reconstructor::train(h, train, o), Error);
  EXPECT_THROW(Reconstructor::train(h, train.topRows(10), {}), Error);
  const Reconstructor r = Reconstructor::train(h, train, {});
  EXPECT_THROW(r.reconstruct(Eigen::VectorXd::Zero(3)), Error);
  EXPECT_THROW(parse_method("pca"), Error);
  EXPECT_THROW(reflectance_set("koivisto"), Error);
}

TEST(ReflectanceSets, LoadOnTheGrid) {
  const Eigen::MatrixXd m = reflectance_set("munsell"), v = reflectance_set("vrhel");
  EXPECT_EQ(m.rows(), 61);
  EXPECT_EQ(m.cols(), 462);
  EXPECT_EQ(v.cols(), 170);
  EXPECT_GE(m.minCoeff(), 0.0);
  EXPECT_LE(v.maxCoeff(), 1.0);
}

}  // namespace
}  // namespace appfab::color

namespace appfab::color {
namespace {

TEST(BandColorimeter, EqualsReconstructionThenTristimulusSum) {
  const BandResponses h = gaussian_band_responses(kBands);
  const Reconstructor r = default_reconstructor(h);
  const Spectrum a = illuminant("A");
  const BandColorimeter c(r, a, 0.9);
  const std::vector<double> v{0.2, 0.35, 0.5, 0.45, 0.3};
  Eigen::VectorXd scaled = 0.9 * Eigen::Map<const Eigen::VectorXd>(v.data(), 5);
  const Eigen::VectorXd spectrum = r.reconstruct(scaled);
  const TristimulusWeights w = tristimulus_weights(a, r.wavelengths_nm());
  const Xyz expected = w.xyz(std::vector<double>(spectrum.data(), spectrum.data() + spectrum.size()));
  const Xyz got = c.xyz(v);
  EXPECT_NEAR(got.X, expected.X, 1e-10);
  EXPECT_NEAR(got.Y, expected.Y, 1e-10);
  EXPECT_NEAR(got.Z, expected.Z, 1e-10);
  EXPECT_LT((c.spectrum(v) - spectrum).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(c.white().Y, 100.0, 1e-10);
  EXPECT_THROW(c.lab({0.5, 0.5}), Error);
  EXPECT_THROW(BandColorimeter(r, a, 0.0), Error);
}

}  // namespace
}  // namespace appfab::color

namespace appfab::color {
namespace {

TEST(Reconstruction, HeldBackMunsellSpectraComeBackWithinTheDocumentedError) {
  // docs/colour.md (bench_color_reconstruction): trained on the even Munsell half, the odd half
  // comes back at mean ΔE00 0.52, p95 1.33 under D65 with the default method. A person barely
  // sees ΔE00 1: the mean must stay below 0.6 and the p95 below 1.5.
  const BandResponses h = gaussian_band_responses(kBands);
  const Eigen::MatrixXd m = reflectance_set("munsell");
  Eigen::MatrixXd train(m.rows(), (m.cols() + 1) / 2), held(m.rows(), m.cols() / 2);
  for (Eigen::Index i = 0; i < m.cols(); ++i) (i % 2 == 0 ? train.col(i / 2) : held.col(i / 2)) = m.col(i);
  const Reconstructor r = Reconstructor::train(h, train, {});
  const TristimulusWeights w = tristimulus_weights(illuminant("D65"), h.wavelengths_nm);
  std::vector<double> de;
  for (Eigen::Index i = 0; i < held.cols(); ++i) {
    const Eigen::VectorXd est = r.reconstruct(h.apply(held.col(i)));
    de.push_back(ciede2000(w.lab(std::vector<double>(held.col(i).data(), held.col(i).data() + held.rows())),
                           w.lab(std::vector<double>(est.data(), est.data() + est.size()))));
  }
  std::sort(de.begin(), de.end());
  double mean = 0;
  for (double e : de) mean += e;
  mean /= double(de.size());
  EXPECT_LT(mean, 0.6);
  EXPECT_LT(de[std::size_t(0.95 * double(de.size() - 1) + 0.5)], 1.5);
}

}  // namespace
}  // namespace appfab::color
