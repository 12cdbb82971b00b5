#include "appfab/mesh/solid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"

namespace appfab::mesh {
namespace {

HeightMap bumpy(int n, std::uint64_t seed) {
  HeightMap m(n, n, 0.5, 0.0, 0.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(1.0f, 3.0f);
  for (float& z : m.z_mm) z = u(rng);
  return m;
}

TEST(Solid, BoxVolumeAndChecks) {
  HeightMap m(5, 4, 1.0, 0.0, 0.0, 2.0f);  // samples x ∈ [0.5, 4.5], y ∈ [0.5, 3.5]
  const Solid s = build_heightfield_solid(m);
  EXPECT_NEAR(signed_volume_mm3(s), 4.0 * 3.0 * 2.0, 1e-9);
  const SolidCheck c = check_solid(s);
  EXPECT_TRUE(c.ok());
  EXPECT_NEAR(c.volume_mm3, 24.0, 1e-9);
  // Euler characteristic of a sphere: V − E + F = 2 with E = 3F/2.
  EXPECT_EQ(static_cast<long>(c.vertices) - static_cast<long>(c.faces) * 3 / 2 + static_cast<long>(c.faces),
            2);
  EXPECT_NO_THROW(require_valid_solid(c, "box"));
}

TEST(Solid, RandomHeightFieldIsClosedOutwardAndSimple) {
  const Solid s = build_heightfield_solid(bumpy(12, 4));
  const SolidCheck c = check_solid(s);
  EXPECT_TRUE(c.valid);
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.outward);
  EXPECT_FALSE(c.self_intersecting);
  EXPECT_NEAR(c.volume_mm3, signed_volume_mm3(s), 1e-9);
  EXPECT_GT(c.volume_mm3, 0);
}

TEST(Solid, FlippedFacesFailTheOrientationCheck) {
  Solid s = build_heightfield_solid(bumpy(6, 1));
  for (auto& f : s.faces) std::swap(f[1], f[2]);
  const SolidCheck c = check_solid(s);
  EXPECT_TRUE(c.closed);
  EXPECT_FALSE(c.outward);
  EXPECT_THROW(require_valid_solid(c, "flipped"), Error);
}

TEST(Solid, OpenMeshFailsTheClosedCheck) {
  Solid s = build_heightfield_solid(bumpy(6, 2));
  s.faces.pop_back();
  EXPECT_FALSE(check_solid(s).closed);
}

TEST(Solid, NonPositiveHeightIsRefusedByName) {
  HeightMap m = bumpy(4, 3);
  m.at(2, 1) = 0.0f;
  try {
    build_heightfield_solid(m);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("(2, 1)"), std::string::npos);
  }
}

TEST(Solid, BottomIsAGradedGridOfLocalTrianglesForEverySize) {
  // Sizes below and above the 32-sample coarse step, square and thin, odd and even.
  for (const auto& [nx, ny] :
       std::vector<std::pair<int, int>>{{2, 2}, {2, 7}, {3, 3}, {5, 4}, {3, 90}, {70, 45}, {130, 97}}) {
    HeightMap m(nx, ny, 0.25, 0.0, 0.0, 1.5f);
    const Solid s = build_heightfield_solid(m);
    const double w = 0.25 * (nx - 1), h = 0.25 * (ny - 1);
    EXPECT_NEAR(signed_volume_mm3(s), w * h * 1.5, 1e-9 * w * h) << nx << "x" << ny;
    const SolidCheck c = check_solid(s);
    EXPECT_TRUE(c.ok()) << nx << "x" << ny;
    EXPECT_EQ(static_cast<long>(c.vertices) - static_cast<long>(c.faces) / 2, 2) << nx << "x" << ny;
    double bottom_area = 0;
    for (const auto& f : s.faces) {
      const auto &a = s.vertices[f[0]], &b = s.vertices[f[1]], &q = s.vertices[f[2]];
      if (a[2] != 0 || b[2] != 0 || q[2] != 0) continue;
      // Seen from below (−z) counter-clockwise: negative signed area seen from above.
      const double area = 0.5 * ((b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]));
      EXPECT_LT(area, 0) << nx << "x" << ny;
      bottom_area -= area;
      if (nx >= 3 && ny >= 3) {  // graded bottom: no triangle spans more than 32 samples
        EXPECT_LE(std::max({a[0], b[0], q[0]}) - std::min({a[0], b[0], q[0]}), 32 * 0.25 + 1e-12);
        EXPECT_LE(std::max({a[1], b[1], q[1]}) - std::min({a[1], b[1], q[1]}), 32 * 0.25 + 1e-12);
      }
    }
    EXPECT_NEAR(bottom_area, w * h, 1e-9 * w * h) << nx << "x" << ny;
  }
}

// A solid whose top is pierced: one top vertex moved by (dx, dy, dz) mm after the solid is built.
Solid with_vertex_moved(const Solid& s, std::size_t v, double dx, double dy, double dz) {
  Solid t = s;
  t.vertices[v][0] += dx;
  t.vertices[v][1] += dy;
  t.vertices[v][2] += dz;
  return t;
}

TEST(Check, TiledSelfIntersectionEqualsTheWholeMeshTest) {
  // One tile holding every face in order is CGAL's whole-mesh does_self_intersect; 8 faces a tile
  // splits a 20 × 20 grid into ~100 tiles, so most intersecting pairs straddle tile borders.
  const Solid base = build_heightfield_solid(bumpy(20, 7));
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> pick(0, 20 * 20 - 1);
  std::uniform_real_distribution<double> shift(-3.0, 3.0), lift(-4.0, 1.0);
  CheckOptions whole, tiled, tiled_one_thread;
  whole.faces_per_tile = std::size_t{1} << 40;
  tiled.faces_per_tile = 8;
  tiled_one_thread.faces_per_tile = 8;
  tiled_one_thread.threads = 1;
  int hits = 0, clean = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Solid s = with_vertex_moved(base, static_cast<std::size_t>(pick(rng)), shift(rng), shift(rng),
                                      trial % 4 == 0 ? 0.0 : lift(rng));
    const SolidCheck a = check_solid(s, whole), b = check_solid(s, tiled),
                     c = check_solid(s, tiled_one_thread);
    ASSERT_TRUE(a.valid && a.closed) << trial;
    EXPECT_EQ(a.self_intersecting, b.self_intersecting) << trial;
    EXPECT_EQ(a.self_intersecting, c.self_intersecting) << trial;
    (a.self_intersecting ? hits : clean)++;
  }
  // Both answers occur, so the comparison means something.
  EXPECT_GT(hits, 5);
  EXPECT_GT(clean, 2);
}

TEST(Check, FindsAPierceThroughTheBottomAndAFoldAcrossTiles) {
  const Solid base = build_heightfield_solid(bumpy(40, 9));
  CheckOptions tiled;
  tiled.faces_per_tile = 16;
  EXPECT_FALSE(check_solid(base, tiled).self_intersecting);
  // Vertex (20, 20) pushed 10 mm down: its top faces cross the bottom (z = 0).
  EXPECT_TRUE(check_solid(with_vertex_moved(base, 20 * 40 + 20, 0, 0, -10.0), tiled).self_intersecting);
  // Vertex (5, 5) dragged 8 mm (16 samples) sideways over its neighbours: the top folds over itself.
  EXPECT_TRUE(check_solid(with_vertex_moved(base, 5 * 40 + 5, 8.0, 0, 0), tiled).self_intersecting);
}

TEST(Check, OptionsAreValidatedByName) {
  const Solid s = build_heightfield_solid(bumpy(4, 1));
  CheckOptions o;
  o.faces_per_tile = 0;
  try {
    check_solid(s, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("faces_per_tile"), std::string::npos);
  }
  o = {};
  o.threads = -1;
  EXPECT_THROW(check_solid(s, o), Error);
}

TEST(Check, EmptySolidHasNoSelfIntersectionAndNoVolume) {
  const SolidCheck c = check_solid(Solid{});
  EXPECT_FALSE(c.self_intersecting);
  EXPECT_FALSE(c.ok());  // volume 0
}

TEST(Check, NonFiniteCoordinateIsNotValid) {
  Solid s = build_heightfield_solid(bumpy(4, 2));
  s.vertices[3][2] = std::nan("");
  const SolidCheck c = check_solid(s);
  EXPECT_FALSE(c.valid);
  EXPECT_FALSE(c.ok());
}

TEST(Writers, BinaryStlLayoutAndObj) {
  const Solid s = build_heightfield_solid(bumpy(4, 5));
  const auto dir = std::filesystem::temp_directory_path() / ("appfab_mesh_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string stl = (dir / "a.stl").string(), obj = (dir / "a.obj").string();
  write_stl_binary(stl, s, {1.0, 1.0, 1.0});
  const std::string bytes = read_file(stl);
  ASSERT_EQ(bytes.size(), 84 + 50 * s.faces.size());
  std::uint32_t n;
  std::memcpy(&n, bytes.data() + 80, 4);
  EXPECT_EQ(n, s.faces.size());
  float first[12];
  std::memcpy(first, bytes.data() + 84, 48);
  const auto& v0 = s.vertices[s.faces[0][0]];
  EXPECT_FLOAT_EQ(first[3], static_cast<float>(v0[0] + 1.0));
  EXPECT_NEAR(first[2], 1.0, 0.9);  // a top face: normal points up-ish
  float minc = 1e9f;
  for (std::size_t f = 0; f < n; ++f) {
    float rec[12];
    std::memcpy(rec, bytes.data() + 84 + 50 * f, 48);
    for (int k = 3; k < 12; ++k) minc = std::min(minc, rec[k]);
  }
  EXPECT_GT(minc, 0.0f);  // positive octant
  write_obj(obj, s);
  std::istringstream in(read_file(obj));
  std::size_t nv = 0, nf = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) == 0) ++nv;
    if (line.rfind("f ", 0) == 0) ++nf;
  }
  EXPECT_EQ(nv, s.vertices.size());
  EXPECT_EQ(nf, s.faces.size());
#ifdef APPFAB_ADMESH
  // The independent checker: admesh reports no repairs on a good mesh.
  const std::string log = (dir / "admesh.txt").string();
  const std::string cmd = std::string(APPFAB_ADMESH) + " '" + stl + "' > '" + log + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string out = read_file(log);
  for (const char* key : {"Degenerate facets", "Edges fixed", "Facets removed", "Facets added",
                          "Facets reversed", "Backwards edges"}) {
    const auto at = out.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    const auto colon = out.find(':', at);
    EXPECT_EQ(std::stoi(out.substr(colon + 1)), 0) << key << "\n" << out;
  }
  const auto parts = out.find("Number of parts");
  ASSERT_NE(parts, std::string::npos);
  EXPECT_EQ(std::stoi(out.substr(out.find(':', parts) + 1)), 1);
#endif
  std::filesystem::remove_all(dir);
}

TEST(Writers, ObjTextRoundTripsVerticesAndFacesAndStlBytesMatchTheFile) {
  const Solid s = build_heightfield_solid(bumpy(7, 6));
  std::istringstream in(obj_text(s));
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<std::uint32_t, 3>> f;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      std::array<double, 3> p{};
      ls >> p[0] >> p[1] >> p[2];
      v.push_back(p);
    } else if (tag == "f") {
      std::array<std::uint32_t, 3> q{};
      ls >> q[0] >> q[1] >> q[2];
      f.push_back({q[0] - 1, q[1] - 1, q[2] - 1});
    }
  }
  ASSERT_EQ(v.size(), s.vertices.size());
  ASSERT_EQ(f.size(), s.faces.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(v[i][d], s.vertices[i][d], 1e-8 * (1 + std::abs(s.vertices[i][d])));
  EXPECT_EQ(f, s.faces);
  const auto dir = std::filesystem::temp_directory_path() / ("appfab_mesh_b" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string stl = (dir / "b.stl").string();
  write_stl_binary(stl, s, {2.0, 2.0, 2.0});
  EXPECT_EQ(read_file(stl), stl_binary_bytes(s, {2.0, 2.0, 2.0}));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace appfab::mesh
