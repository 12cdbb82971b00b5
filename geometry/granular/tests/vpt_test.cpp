// Volumetric path tracing (vpt.h) against exact and independent references.
#include "appfab/granular/vpt.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "appfab/core/error.h"
#include "appfab/optics/mc.h"
#include "error_of.h"
#include "half_space_oracle.h"

namespace appfab::granular {
namespace {

using testing::exact_half_space_reflectance;

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(ChandrasekharH, MatchesAddingDoublingAtAlbedo08) {
  // Prahl's adding-doubling for a thick matched slab, alpha = 0.8, g = 0: R = 0.28525 (as quoted in
  // ../shared/notes/granular-media.md; Prahl 1995, "The adding-doubling method").
  EXPECT_NEAR(exact_half_space_reflectance(0.8), 0.28525, 2e-5);
}

struct HalfSpaceCase {
  double albedo;
  std::uint64_t photons;
};

class VptHalfSpace : public ::testing::TestWithParam<HalfSpaceCase> {};

TEST_P(VptHalfSpace, ReproducesChandrasekharReflectanceWithin3Sigma) {
  const auto [albedo, photons] = GetParam();
  Medium m;
  m.sigma_t_per_mm = 1;
  m.albedo = albedo;
  VptOptions o;
  o.photons = photons;
  o.seed = 11;
  const VptResult r = run_vpt(SlabShape{kInf}, m, Beam{}, o);
  const double exact = exact_half_space_reflectance(albedo);
  EXPECT_NEAR(r.reflectance, exact, 3 * r.reflectance_stderr) << "alpha = " << albedo;
  EXPECT_LT(r.reflectance_stderr, 0.002);  // the test can fail: 3 sigma is < 0.6 % of R
  EXPECT_EQ(r.transmittance, 0.0);
  EXPECT_NEAR(r.reflectance + r.absorbed, 1.0, 5 * r.reflectance_stderr);
}

INSTANTIATE_TEST_SUITE_P(Albedos, VptHalfSpace,
                         ::testing::Values(HalfSpaceCase{0.9, 200000}, HalfSpaceCase{0.99, 200000},
                                           HalfSpaceCase{0.999, 60000}, HalfSpaceCase{0.9999, 30000}),
                         [](const ::testing::TestParamInfo<HalfSpaceCase>& p) {
                           std::string name = "albedo_" + std::to_string(p.param.albedo).substr(0, 6);
                           for (char& c : name) c = c == '.' ? '_' : c;
                           return name;
                         });

// The project's MC engine (optics/mc.h, MCML-validated) on index-matched slabs: R and T agree within
// 3 combined standard errors.
TEST(Vpt, AgreesWithTheMcEngineOnSlabs) {
  struct Case {
    double albedo, sigma_t, g, d;
  };
  for (const Case c : {Case{0.9, 10, 0.75, 0.2}, Case{0.99, 2, 0.0, 1.5}, Case{0.95, 5, -0.3, 0.7}}) {
    optics::McOptions mo;
    mo.photons = 200000;
    mo.seed = 3;
    const optics::McResult mc =
        optics::run_mc(optics::McSlab{{optics::McLayer{c.albedo, c.sigma_t, c.g, 1.0, c.d}}, 1.0, 1.0},
                       optics::McSource{}, mo);
    Medium m;
    m.sigma_t_per_mm = c.sigma_t;
    m.albedo = c.albedo;
    m.phase = PhaseFunction::henyey_greenstein(c.g);
    VptOptions o;
    o.photons = 200000;
    o.seed = 5;
    const VptResult v = run_vpt(SlabShape{c.d}, m, Beam{}, o);
    EXPECT_NEAR(v.reflectance, mc.diffuse_reflectance,
                3 * std::hypot(v.reflectance_stderr, mc.diffuse_reflectance_stderr))
        << "albedo " << c.albedo << " g " << c.g;
    EXPECT_NEAR(v.transmittance, mc.transmittance,
                3 * std::hypot(v.transmittance_stderr, mc.transmittance_stderr))
        << "albedo " << c.albedo << " g " << c.g;
  }
}

TEST(Vpt, TabulatedPhaseFunctionMatchesItsHenyeyGreenstein) {
  // HG g = 0.6 tabulated on 4000 bins of cos(theta) against the analytic sampler (van de Hulst slab).
  const PhaseFunction hg = PhaseFunction::henyey_greenstein(0.6);
  std::vector<double> table(4000);
  for (std::size_t i = 0; i < table.size(); ++i) table[i] = hg.density(-1 + 2 * (double(i) + 0.5) / 4000);
  Medium a;
  a.sigma_t_per_mm = 10;
  a.albedo = 0.9;
  a.phase = hg;
  Medium b = a;
  b.phase = PhaseFunction::tabulated(table);
  EXPECT_NEAR(b.phase.mean_cosine(), 0.6, 1e-3);
  VptOptions o;
  o.photons = 200000;
  const VptResult ra = run_vpt(SlabShape{0.5}, a, Beam{}, o);
  o.seed = 2;
  const VptResult rb = run_vpt(SlabShape{0.5}, b, Beam{}, o);
  EXPECT_NEAR(ra.reflectance, rb.reflectance, 3 * std::hypot(ra.reflectance_stderr, rb.reflectance_stderr));
  EXPECT_NEAR(ra.transmittance, rb.transmittance,
              3 * std::hypot(ra.transmittance_stderr, rb.transmittance_stderr));
}

TEST(Vpt, ResultsDoNotDependOnTheThreadCount) {
  Medium m;
  m.sigma_t_per_mm = 3;
  m.albedo = 0.98;
  m.phase = PhaseFunction::henyey_greenstein(0.5);
  VptOptions o;
  o.photons = 3 * kVptBlockPhotons + 17;  // a partial last block
  o.diffusion.enabled = true;
  o.threads = 1;
  const VptResult one = run_vpt(SphereShape{2.0}, m, Beam{}, o);
  o.threads = 2;
  const VptResult two = run_vpt(SphereShape{2.0}, m, Beam{}, o);
  o.threads = 5;
  const VptResult five = run_vpt(SphereShape{2.0}, m, Beam{}, o);
  EXPECT_EQ(one.reflectance, two.reflectance);
  EXPECT_EQ(one.reflectance, five.reflectance);
  EXPECT_EQ(one.transmittance, five.transmittance);
  EXPECT_EQ(one.events, five.events);
  EXPECT_EQ(one.R_per_mm2, five.R_per_mm2);
  EXPECT_GT(one.da_evaluations, 0u);
}

// A closed triangle mesh of the sphere gives the analytic sphere's result (same seed, independent
// geometry code: CGAL's AABB tree against the closed-form intersection).
TEST(Vpt, MeshSphereAgreesWithAnalyticSphere) {
  Medium m;
  m.sigma_t_per_mm = 4;
  m.albedo = 0.99;
  m.phase = PhaseFunction::henyey_greenstein(0.3);
  const MeshShape mesh = MeshShape::from_solid(icosphere(1.0, {0, 0, 1.0}, 5), "icosphere");
  EXPECT_NEAR(mesh.volume_mm3(), 4 * std::numbers::pi / 3, 0.01);
  VptOptions o;
  o.photons = 20000;
  o.seed = 9;
  const VptResult a = run_vpt(SphereShape{1.0}, m, Beam{}, o);
  const VptResult b = run_vpt(mesh, m, Beam{}, o);
  EXPECT_NEAR(a.reflectance, b.reflectance,
              3 * std::hypot(a.reflectance_stderr, b.reflectance_stderr) + 0.002);
  EXPECT_NEAR(a.transmittance, b.transmittance,
              3 * std::hypot(a.transmittance_stderr, b.transmittance_stderr) + 0.002);
  EXPECT_NEAR(a.absorbed, b.absorbed, 0.01);
}

// A non-convex mesh: two separate unit cubes 0.5 mm apart as one closed solid. A path that leaves the
// first cube towards the second re-enters it (the gap is vacuum): more scattering events per photon
// than in the first cube alone, and nothing lost in the gap (albedo 1: everything escapes).
TEST(Vpt, PathsReenterANonConvexMesh) {
  auto cubes = [](int count) {
    mesh::Solid s;
    for (int c = 0; c < count; ++c) {
      const double x0 = 1.5 * c;
      const auto base = std::uint32_t(s.vertices.size());
      for (int i = 0; i < 8; ++i)
        s.vertices.push_back({x0 + (i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
      const std::uint32_t f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                      {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
      for (const auto& t : f) s.faces.push_back({base + t[0], base + t[1], base + t[2]});
    }
    return s;
  };
  const MeshShape one = MeshShape::from_solid(cubes(1), "one cube");
  const MeshShape two = MeshShape::from_solid(cubes(2), "two cubes");
  Medium m;
  m.sigma_t_per_mm = 0.5;  // most light crosses the first cube unscattered, towards the second
  m.albedo = 1.0;
  VptOptions o;
  o.photons = 20000;
  Beam beam;
  beam.origin_mm = {-1, 0.5, 0.5};
  beam.direction = {1, 0, 0};
  const VptResult r1 = run_vpt(one, m, beam, o);
  const VptResult r2 = run_vpt(two, m, beam, o);
  EXPECT_NEAR(r2.reflectance + r2.transmittance, 1.0, 1e-9);
  EXPECT_EQ(r2.absorbed, 0.0);
  EXPECT_GT(r2.events_per_photon, r1.events_per_photon * 1.3);
}

TEST(Vpt, RejectsBadInputsNamingTheField) {
  Medium m;
  const auto message = [](const std::function<void()>& f) { return appfab::testing::error_of(f); };
  m.albedo = 1.2;  // a negative absorption coefficient
  EXPECT_NE(message([&] { run_vpt(SlabShape{}, m, Beam{}, {}); }).find("medium.albedo"), std::string::npos);
  m.albedo = 0.9;
  m.sigma_t_per_mm = 0;
  EXPECT_NE(message([&] { run_vpt(SlabShape{}, m, Beam{}, {}); }).find("medium.sigma_t_per_mm"),
            std::string::npos);
  m.sigma_t_per_mm = 1;
  Beam away;
  away.direction = {0, 0, -1};
  EXPECT_NE(message([&] { run_vpt(SphereShape{1}, m, away, {}); }).find("misses the medium"),
            std::string::npos);
  VptOptions o;
  o.photons = 0;
  EXPECT_NE(message([&] { run_vpt(SlabShape{}, m, Beam{}, o); }).find("vpt.photons"), std::string::npos);
  mesh::Solid open = icosphere(1, {0, 0, 1}, 1);
  open.faces.pop_back();
  EXPECT_NE(message([&] {
              MeshShape::from_solid(open, "'grain.stl'");
            }).find("'grain.stl': the mesh is not closed"),
            std::string::npos);
  mesh::Solid inverted = icosphere(1, {0, 0, 1}, 1);
  for (auto& f : inverted.faces) std::swap(f[1], f[2]);
  EXPECT_NE(message([&] { MeshShape::from_solid(inverted, "m"); }).find("not oriented outward"),
            std::string::npos);
  EXPECT_NE(message([&] { MeshShape::from_solid(mesh::Solid{}, "m"); }).find("no faces"), std::string::npos);
}

}  // namespace
}  // namespace appfab::granular
