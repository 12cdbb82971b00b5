// ρ at the measurement's refractive index (eq. 3.2 depends on η through the Fresnel interfaces):
// samples of index 1.33, 1.41 and 1.50 whose ρ comes from the exact transport solver (not from the
// table the fitter uses) fit their albedo and reduced mean free path as well as the 1.41 one does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "appfab/core/error.h"
#include "appfab/fit/global.h"
#include "appfab/fit/single.h"
#include "appfab/optics/qd.h"
#include "appfab/optics/rho_table.h"
#include "appfab/optics/rte_slab.h"

namespace appfab::fit {
namespace {

struct Truth {
  double albedo, sigma_t_per_mm;
};

// The defects report's sample (α 0.985 in a 15 mm slab, σt d = 45) and two more across the range.
const Truth kBands[] = {{0.985, 3.0}, {0.995, 2.0}, {0.97, 5.0}};
constexpr double kThicknessMm = 15.0;

// A virtual sample of index eta: QD profile (eq. 3.1) at eta, ρ from the exact slab RTE solution at
// eta (rte_slab.h), in the ρ table's convention (R_esc / (1 − 2C1(1/η))).
Measurement virtual_sample(double eta) {
  Measurement m;
  m.sample = "virtual eta " + std::to_string(eta);
  m.thickness_mm = kThicknessMm;
  m.eta = eta;
  double nm = 450;
  for (const Truth& t : kBands) {
    BandMeasurement b;
    b.centre_nm = nm;
    nm += 50;
    optics::RteMedium medium;
    medium.albedo = t.albedo;
    medium.eta = eta;
    b.rho = optics::RteSolver(medium).solve(t.sigma_t_per_mm * kThicknessMm).diffuse_reflectance /
            optics::rho_exit_normalization(eta);
    for (double r = 0.9; r <= 12.0; r += 0.1) b.r_mm.push_back(r);
    b.profile.resize(b.r_mm.size());
    optics::qd_gaussians(t.albedo, t.sigma_t_per_mm, eta, kThicknessMm).profile(b.r_mm, b.profile.data());
    for (double v : b.profile) b.profile_sigma.push_back(1e-3 * v);
    m.bands.push_back(b);
  }
  return m;
}

struct Errors {
  double albedo = 0, mfp = 0;  // |Δα|, |Δ(1/σt)| / (1/σt), worst band
};

Errors fit_errors(double eta) {
  const Measurement m = virtual_sample(eta);
  const MaterialFit f = fit_material(ForwardModel::at_eta(eta), m, SingleFitOptions{});
  Errors e;
  for (std::size_t b = 0; b < f.bands.size(); ++b) {
    e.albedo = std::max(e.albedo, std::abs(f.bands[b].albedo - kBands[b].albedo));
    e.mfp = std::max(e.mfp, std::abs(kBands[b].sigma_t_per_mm / f.bands[b].sigma_t_per_mm - 1));
  }
  return e;
}

TEST(FitEta, SamplesAt133And150FitAsWellAsAt141) {
  const Errors ref = fit_errors(1.41);
  // At 1.41 only the table's own interpolation error (3e-4 in ρ) separates the fit from the truth.
  EXPECT_LT(ref.albedo, 2e-4);
  EXPECT_LT(ref.mfp, 0.01);
  std::printf("eta 1.41: worst albedo error %.3g, worst reduced-mfp error %.3g\n", ref.albedo, ref.mfp);
  for (double eta : {1.33, 1.50}) {
    const Errors e = fit_errors(eta);
    std::printf("eta %.2f: worst albedo error %.3g, worst reduced-mfp error %.3g\n", eta, e.albedo, e.mfp);
    EXPECT_LE(e.albedo, 2 * ref.albedo + 1e-4) << "eta " << eta << " (1.41: " << ref.albedo << ")";
    EXPECT_LE(e.mfp, 2 * ref.mfp + 0.005) << "eta " << eta << " (1.41: " << ref.mfp << ")";
  }
}

TEST(FitEta, AModelOfAnotherIndexIsRefusedNamingBoth) {
  const Measurement m = virtual_sample(1.50);
  // The default model is 1.41's: fitting a 1.50 sample with it would invert ρ with the wrong table.
  try {
    fit_material(ForwardModel{}, m, SingleFitOptions{});
    FAIL();
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(m.sample), std::string::npos) << what;
    EXPECT_NE(what.find("1.5"), std::string::npos) << what;
    EXPECT_NE(what.find("1.41"), std::string::npos) << what;
  }
  // A model whose table is not for its own eta.
  ForwardModel mixed;
  mixed.eta = 1.50;
  EXPECT_THROW(fit_material(mixed, m, SingleFitOptions{}), Error);
  EXPECT_NO_THROW(ForwardModel::at_eta(1.50).validate());
  EXPECT_EQ(ForwardModel::at_eta(1.50).rho_table->eta(), 1.50);
  EXPECT_THROW(ForwardModel::at_eta(0.5), Error);
}

TEST(FitEta, ADatabaseOfMixedIndicesNamesTheSampleThatDiffers) {
  Database db;
  db.components = {"base"};
  for (double eta : {1.41, 1.50}) {
    DatabaseSample s;
    s.measurement = virtual_sample(eta);
    s.name = s.measurement.sample;
    s.concentrations = {{"base", 1.0}};
    db.samples.push_back(s);
  }
  try {
    prepare_database(ForwardModel::at_eta(1.41), db, SingleFitOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(db.samples[1].name), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace appfab::fit
