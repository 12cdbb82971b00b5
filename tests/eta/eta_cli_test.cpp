// ρ at the measurement's refractive index, end to end: virtual samples of index 1.33, 1.41 and 1.50
// (their ρ from the exact transport solver at that index, not from a table) go through the virtual
// instrument (`appfab measure --virtual`) and `appfab fit material`; the 1.33 and 1.50 ones must fit
// their albedo and reduced mean free path as well as the 1.41 one does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../../sdk/camera/tests/half_geometry.h"
#include "appfab/calibration/virtual_instrument.h"
#include "appfab/io/atomic_file.h"
#include "appfab/optics/rho_table.h"
#include "appfab/optics/rte_slab.h"
#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {

struct Truth {
  double albedo, sigma_t_per_mm;
};
// The defects report's case (α 0.985, 15 mm, σt d = 45) first, then lighter and darker materials.
const Truth kBands[] = {{0.985, 3.0}, {0.99, 4.0}, {0.995, 2.5}, {0.97, 5.0}, {0.997, 2.0}};
constexpr double kThicknessMm = 15.0;

double exact_rho(double albedo, double optical_thickness, double eta) {
  optics::RteMedium m;
  m.albedo = albedo;
  m.eta = eta;
  return optics::RteSolver(m).solve(optical_thickness).diffuse_reflectance /
         optics::rho_exit_normalization(eta);
}

struct Errors {
  double albedo = 0, mfp = 0;  // worst band: |Δα| and |Δ(1/σt)| / (1/σt)
};

Errors measure_and_fit(double eta, const TempDir& dir) {
  const camera::DeviceGeometry g = camera::testing::half_resolution_geometry();
  const std::string tag = std::to_string(static_cast<int>(std::lround(eta * 100)));
  const std::string geometry = dir / ("geometry" + tag + ".json"), sample = dir / ("sample" + tag + ".json"),
                    measurement = dir / ("m" + tag + ".json");
  write_file_atomic(geometry, camera::to_json(g).dump());
  nlohmann::json s = {{"format", "appfab.virtual_sample"},
                      {"version", 1},
                      {"name", "eta " + tag},
                      {"eta", eta},
                      {"model", "qd"},
                      {"bands", nlohmann::json::array()}};
  for (int b = 0; b < g.band_count(); ++b)
    s["bands"].push_back(
        {{"centre_nm", g.band_centres_nm[b]},
         {"albedo", kBands[b].albedo},
         {"sigma_t_per_mm", kBands[b].sigma_t_per_mm},
         {"rho", exact_rho(kBands[b].albedo, kBands[b].sigma_t_per_mm * kThicknessMm, eta)}});
  write_file_atomic(sample, s.dump());
  const auto run = run_command({appfab(), "measure", "--virtual", "--sample", sample, "--geometry", geometry,
                                "--thickness-mm", std::to_string(kThicknessMm), "--no-noise", "--drift", "0",
                                "--work-dir", dir / ("sessions" + tag), "--out", measurement});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const auto fit = run_command({appfab(), "fit", "material", "--measurement", measurement, "--json"});
  EXPECT_EQ(fit.exit_code, 0) << fit.err;
  Errors e;
  if (fit.exit_code != 0) return {1, 1};
  const auto doc = nlohmann::json::parse(fit.out);
  EXPECT_EQ(doc.at("bands").size(), static_cast<std::size_t>(g.band_count()));
  for (std::size_t b = 0; b < doc.at("bands").size(); ++b) {
    const auto& fb = doc["bands"][b];
    e.albedo = std::max(e.albedo, std::abs(fb.at("albedo").get<double>() - kBands[b].albedo));
    e.mfp = std::max(e.mfp, std::abs(kBands[b].sigma_t_per_mm / fb.at("sigma_t_per_mm").get<double>() - 1));
  }
  return e;
}

TEST(EtaCli, VirtualSamplesAt133And150FitAsWellAsAt141) {
  TempDir dir("appfab_eta_cli");
  const Errors ref = measure_and_fit(1.41, dir);
  EXPECT_LT(ref.albedo, 1e-3);
  EXPECT_LT(ref.mfp, 0.02);
  std::printf("eta 1.41: worst albedo error %.3g, worst reduced-mfp error %.3g\n", ref.albedo, ref.mfp);
  for (double eta : {1.33, 1.50}) {
    const Errors e = measure_and_fit(eta, dir);
    std::printf("eta %.2f: worst albedo error %.3g, worst reduced-mfp error %.3g\n", eta, e.albedo, e.mfp);
    EXPECT_LE(e.albedo, 2 * ref.albedo + 1e-4) << "eta " << eta << " (1.41: " << ref.albedo << ")";
    EXPECT_LE(e.mfp, 2 * ref.mfp + 0.005) << "eta " << eta << " (1.41: " << ref.mfp << ")";
  }
}

// `appfab optics rho --eta N` answers at that index (and agrees with --exact), without a table file.
TEST(EtaCli, OpticsRhoAnswersAtTheRequestedIndex) {
  for (double eta : {1.33, 1.47}) {
    const auto r = run_command({appfab(), "optics", "rho", "--albedo", "0.985", "--optical-thickness", "45",
                                "--eta", std::to_string(eta), "--exact", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto doc = nlohmann::json::parse(r.out);
    EXPECT_NEAR(doc.at("eta").get<double>(), eta, 1e-9);
    EXPECT_NEAR(doc.at("rho").get<double>() / doc.at("rho_exact").get<double>(), 1.0, 3e-4) << eta;
  }
}

// `appfab recipe predict` previews at the recipe's target's index (prediction.eta) or --eta: its ρ is
// the exact solver's at that index for the mixed albedo and extinction it prints.
TEST(EtaCli, RecipePredictUsesTheTargetsIndex) {
  TempDir dir("appfab_eta_predict");
  const std::string pigments = dir / "p.json", recipe = dir / "r.json";
  auto r = run_command({appfab(), "bench", "table-a3", "--out", pigments});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  write_file_atomic(recipe, R"({"format":"appfab.recipe","version":1,"name":"eta 1.50",
      "concentrations":{"white":0.002,"yellow":0.0004},"thickness_mm":15,"prediction":{"eta":1.5}})");
  for (const std::vector<std::string>& extra : {std::vector<std::string>{}, {"--eta", "1.33"}}) {
    const double eta = extra.empty() ? 1.5 : 1.33;
    std::vector<std::string> args = {appfab(),   "recipe", "predict", "--pigments",  pigments,
                                     "--recipe", recipe,   "--out",   dir / "m.json"};
    args.insert(args.end(), extra.begin(), extra.end());
    r = run_command(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    int bands = 0;
    std::size_t pos = 0;
    for (std::size_t nl; (nl = r.out.find('\n', pos)) != std::string::npos; pos = nl + 1) {
      double nm = 0, rho = 0, albedo = 0, sigma_t = 0;
      if (std::sscanf(r.out.substr(pos, nl - pos).c_str(), "%lf nm: rho %lf albedo %lf sigma_t %lf", &nm,
                      &rho, &albedo, &sigma_t) != 4)
        continue;
      ++bands;
      EXPECT_NEAR(rho / exact_rho(albedo, sigma_t * 15.0, eta), 1.0, 2e-3)
          << "eta " << eta << ", " << nm << " nm";
    }
    EXPECT_GT(bands, 0) << r.out;
    EXPECT_NEAR(nlohmann::json::parse(read_file(dir / "m.json")).at("eta").get<double>(), eta, 1e-12);
  }
}

// A "qd" virtual sample without a given ρ renders the ρ of its own index (the exact solver's, to the
// table's 3e-4), not the 1.41 table's: the truth the fitter is checked against.
TEST(EtaVirtualSample, QdSampleRendersTheRhoOfItsOwnIndex) {
  const camera::DeviceGeometry g = camera::testing::half_resolution_geometry();
  for (double eta : {1.33, 1.41, 1.50}) {
    calibration::VirtualSample s;
    s.eta = eta;
    for (int b = 0; b < g.band_count(); ++b)
      s.bands.push_back({g.band_centres_nm[b], kBands[b].albedo, kBands[b].sigma_t_per_mm, -1});
    std::vector<double> rendered;
    calibration::make_virtual_scene(s, g, kThicknessMm, &rendered);
    ASSERT_EQ(rendered.size(), s.bands.size());
    for (std::size_t b = 0; b < rendered.size(); ++b)
      EXPECT_NEAR(rendered[b] / exact_rho(kBands[b].albedo, kBands[b].sigma_t_per_mm * kThicknessMm, eta),
                  1.0, 3e-4)
          << "eta " << eta << " band " << b;
  }
}

}  // namespace
}  // namespace appfab::testing
