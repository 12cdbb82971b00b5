#include "appfab/optics/rho_table.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_file.h"
#include "appfab/optics/fresnel.h"
#include "appfab/optics/rte_slab.h"
#include "error_of.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab::optics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double exact_rho(double albedo, double tau, double eta = 1.41) {
  RteMedium m;
  m.albedo = albedo;
  m.eta = eta;
  return RteSolver(m).solve(tau).diffuse_reflectance / rho_exit_normalization(eta);
}

TEST(RhoTable, ExitNormalizationIsExternalHemisphericalTransmittance) {
  // 1 - 2C1(1/eta) = eta^2 (1 - 2C1(eta)) (reciprocity), 0.92166 at 1.41; 1 when index matched.
  EXPECT_NEAR(rho_exit_normalization(1.41), 1.41 * 1.41 * (1 - fresnel_moment_2c1(1.41)), 1e-12);
  EXPECT_NEAR(rho_exit_normalization(1.41), 0.92166, 1e-5);
  EXPECT_NEAR(rho_exit_normalization(1.0), 1.0, 1e-15);
}

TEST(RhoTable, BuiltinMatchesDirectTransportAtHeldOutPoints) {
  const RhoTable& t = RhoTable::builtin();
  EXPECT_EQ(t.eta(), 1.41);
  // Points between nodes in both axes (node spacing 0.05 in log10).
  const double albedos[] = {0.3162, 0.9, 0.99123, 0.99871, 0.999543, 0.9999876};
  const double taus[] = {0.0123, 0.37, 4.44, 61.0, 987.0, kInf};
  for (double a : albedos) {
    RteMedium m;
    m.albedo = a;
    const RteSolver solver(m);
    for (double tau : taus) {
      const double direct = solver.solve(tau).diffuse_reflectance / rho_exit_normalization(1.41);
      EXPECT_NEAR(t.rho(a, tau) / direct - 1, 0, 3e-4) << "albedo " << a << " tau " << tau;
    }
  }
}

TEST(RhoTable, ValuesAreSaneAndMonotone) {
  const RhoTable& t = RhoTable::builtin();
  // White semi-infinite slab: everything escapes, rho -> 1 / (1 - 2C1(1/eta)).
  EXPECT_NEAR(t.rho(0.999999, kInf), 1 / rho_exit_normalization(1.41), 0.01);
  EXPECT_GT(t.rho(0.999999, kInf), t.rho(0.99999, kInf));
  double prev = 0;
  for (double a = 0.05; a < 0.9999; a = 1 - (1 - a) * 0.7) {
    const double r = t.rho(a, 10.0);
    EXPECT_GT(r, prev) << a;
    prev = r;
  }
  EXPECT_LT(t.rho(0.99, 1.0), t.rho(0.99, 10.0));
  // Continuity into the semi-infinite row and the thin-slab extrapolation.
  EXPECT_NEAR(t.rho(0.999, 0.99e5) / t.rho(0.999, 1.01e5) - 1, 0, 1e-9);
  EXPECT_NEAR(t.rho(0.9, 0.5e-3) / t.rho(0.9, 1e-3), 0.5, 1e-12);
  EXPECT_NEAR(t.rho(0.0, 1.0), 0.0, 1e-12);
}

TEST(RhoTable, JetDerivativesMatchCentralDifferences) {
  using J = ceres::Jet<double, 2>;
  const RhoTable& t = RhoTable::builtin();
  for (double a : {0.95, 0.9987}) {
    for (double tau : {0.7, 33.0, 4000.0}) {
      const J r = t.rho(J(a, 0), J(tau, 1));
      const double ha = 1e-7 * (1 - a), ht = 1e-6 * tau;
      const double da = (t.rho(a + ha, tau) - t.rho(a - ha, tau)) / (2 * ha);
      const double dt = (t.rho(a, tau + ht) - t.rho(a, tau - ht)) / (2 * ht);
      EXPECT_NEAR(r.a, t.rho(a, tau), 1e-15);
      EXPECT_NEAR(r.v[0], da, 1e-5 * std::fabs(da) + 1e-9);
      EXPECT_NEAR(r.v[1], dt, 1e-5 * std::fabs(dt) + 1e-9);
    }
  }
  const J inf = t.rho(J(0.99, 0), J(kInf));
  EXPECT_GT(inf.v[0], 0.0);
  EXPECT_EQ(inf.v[1], 0.0);
}

TEST(RhoTable, InverseLookupRoundTrips) {
  const RhoTable& t = RhoTable::builtin();
  for (double a : {0.2, 0.9, 0.99, 0.99931, 0.999987}) {
    for (double tau : {0.5, 20.0, kInf}) {
      const double r = t.rho(a, tau);
      EXPECT_NEAR(std::log10(1 - t.albedo_from_rho(r, tau)), std::log10(1 - a), 1e-9) << a << " " << tau;
    }
  }
  EXPECT_THROW(t.albedo_from_rho(5.0, 1.0), Error);
  EXPECT_THROW(t.albedo_from_rho(-0.1, 1.0), Error);
  EXPECT_THROW(t.rho(1.0, 1.0), Error);
  EXPECT_THROW(t.rho(0.5, 0.0), Error);
}

TEST(RhoTable, BuildSaveLoadRoundTripAndFormatChecks) {
  RhoTableSpec spec;
  spec.eta = 1.3;
  spec.u_min = -3;
  spec.u_step = 0.5;
  spec.v_min = -1;
  spec.v_max = 2;
  spec.v_step = 0.5;
  spec.quadrature_points = 8;
  const RhoTable t = RhoTable::build(spec);
  EXPECT_EQ(t.nu(), 7);
  EXPECT_EQ(t.nv(), 7);
  EXPECT_NEAR(t.node(3, 2) / exact_rho(1 - std::pow(10.0, -1.5), 1.0, 1.3) - 1, 0, 1e-5);
  const std::string path = (std::filesystem::temp_directory_path() / "appfab_rho_test.json").string();
  t.save(path, "test");
  const RhoTable back = RhoTable::load(path);
  EXPECT_EQ(back.eta(), 1.3);
  EXPECT_NEAR(back.rho(0.97, 3.3), t.rho(0.97, 3.3), 1e-9);
  write_file_atomic(path, R"({"format":"appfab.rho_table","version":2})");
  EXPECT_THROW(RhoTable::load(path), Error);
  write_file_atomic(path, R"({"format":"appfab.other","version":1})");
  EXPECT_THROW(RhoTable::load(path), Error);
  write_file_atomic(path, "not json");
  try {
    RhoTable::load(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::filesystem::remove(path);
  spec.u_step = -1;
  EXPECT_THROW(RhoTable::build(spec), Error);
}

// The reader's messages name the file and the field (appfab/io/json_fields.h).
TEST(RhoTable, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const nlohmann::json good = read_json_file(data_path("optics/rho_table_eta1.41.json"));
  const appfab::testing::TempDir dir("rho_table_reader");
  appfab::testing::expect_reader_errors(
      {dir / "rho.json", good, "appfab.rho_table", 1, "/v_log10_optical_thickness/max", "/rho/3/4"},
      [](const std::string& p) { RhoTable::load(p); });
  nlohmann::json j = good;
  j["rho"][2][1] = -0.5;
  appfab::testing::write_json(dir / "rho.json", j);
  EXPECT_EQ(appfab::testing::error_of([&] { RhoTable::load(dir / "rho.json"); }),
            "'" + (dir / "rho.json") + "': rho[2][1]: -0.5: must be >= 0");
}

// The table a measurement of index eta gets (for_eta): shipped, interpolated between shipped indices,
// matches the exact solver at that eta as closely as the built-in table does at 1.41 (3e-4 between
// nodes, BuiltinMatchesDirectTransportAtHeldOutPoints), and differs from the 1.41 table by far more.
TEST(RhoTable, ForEtaMatchesTheExactSolverAtTheMeasurementsIndex) {
  const double albedos[] = {0.9, 0.985, 0.99871, 0.999543};
  const double taus[] = {0.37, 4.44, 45.0, kInf};
  for (double eta : {1.33, 1.38, 1.47, 1.50, 1.58}) {
    const RhoTable& t = RhoTable::for_eta(eta);
    EXPECT_EQ(t.eta(), eta);
    for (double a : albedos) {
      RteMedium m;
      m.albedo = a;
      m.eta = eta;
      const RteSolver solver(m);
      for (double tau : taus) {
        const double exact = solver.solve(tau).diffuse_reflectance / rho_exit_normalization(eta);
        EXPECT_NEAR(t.rho(a, tau) / exact - 1, 0, 3e-4) << "eta " << eta << " albedo " << a << " tau " << tau;
      }
    }
  }
  // The defects report's case: alpha 0.985 at optical thickness 45.
  EXPECT_NEAR(RhoTable::for_eta(1.41).rho(0.985, 45.0), 0.606, 5e-4);
  EXPECT_NEAR(RhoTable::for_eta(1.47).rho(0.985, 45.0), 0.588, 5e-4);
}

TEST(RhoTable, ForEtaKeepsOneTablePerIndexAndRejectsBadIndices) {
  EXPECT_EQ(&RhoTable::for_eta(1.41), &RhoTable::builtin());
  const RhoTable& a = RhoTable::for_eta(1.44);
  EXPECT_EQ(&RhoTable::for_eta(1.44), &a);
  EXPECT_NE(&RhoTable::for_eta(1.45), &a);
  EXPECT_EQ(RhoTable::for_eta(1.45).eta(), 1.45);
  // The shipped tables share the built-in grid (interpolation is node by node).
  for (double eta : RhoTable::shipped_etas()) {
    const RhoTable& s = RhoTable::for_eta(eta);
    EXPECT_EQ(s.nu(), RhoTable::builtin().nu()) << eta;
    EXPECT_EQ(s.nv(), RhoTable::builtin().nv()) << eta;
  }
  for (double bad : {0.9, 3.5, std::nan("")}) {
    try {
      RhoTable::for_eta(bad);
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("eta"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace appfab::optics
