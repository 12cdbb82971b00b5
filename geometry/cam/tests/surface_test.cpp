#include "appfab/cam/surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "error_of.h"
#include "synthetic.h"

namespace appfab::cam {
namespace {

using testing::temp_dir;

// A closed box [0,a] x [0,b] x [0,h] as 12 outward-facing triangles.
std::vector<Triangle> box(double a, double b, double h) {
  const std::array<std::array<double, 3>, 8> v{
      {{0, 0, 0}, {a, 0, 0}, {a, b, 0}, {0, b, 0}, {0, 0, h}, {a, 0, h}, {a, b, h}, {0, b, h}}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::vector<Triangle> t;
  for (const auto& k : f) t.push_back({{v[k[0]], v[k[1]], v[k[2]]}});
  return t;
}

std::string ascii_stl(const std::vector<Triangle>& tris) {
  std::string s = "solid box\n";
  for (const auto& t : tris) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (const auto& v : t.v)
      s += "   vertex " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) +
           "\n";
    s += "  endloop\n endfacet\n";
  }
  return s + "endsolid box\n";
}

std::string binary_stl(const std::vector<Triangle>& tris) {
  std::string s(80, ' ');
  const std::uint32_t n = static_cast<std::uint32_t>(tris.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    float rec[12] = {0, 0, 0};
    for (int v = 0; v < 3; ++v)
      for (int c = 0; c < 3; ++c) rec[3 + v * 3 + c] = static_cast<float>(t.v[v][c]);
    s.append(reinterpret_cast<const char*>(rec), sizeof rec);
    s.append(2, '\0');
  }
  return s;
}

// A box [x0, x0 + a] x [y0, y0 + b] x [z0, z0 + h].
std::vector<Triangle> box_at(double x0, double y0, double z0, double a, double b, double h) {
  std::vector<Triangle> t = box(a, b, h);
  for (auto& tri : t)
    for (auto& v : tri.v) v[0] += x0, v[1] += y0, v[2] += z0;
  return t;
}

// The raster of an STL whose extent is not a whole number of pixels (a lens's STL: its samples,
// moved by the writer's 1 mm margin, span 9.95 mm at 0.05 mm, or 99.9375 mm) is all top surface:
// no sample beyond the mesh's far edges, where no top triangle lies, takes the mesh's base (which
// put a 3 mm wall down to the base inside the design and made the base the design's floor). The
// grid is centred on the extent, which it covers.
TEST(Stl, RasterOfAnExtentNotAWholeNumberOfPixelsHoldsOnlyTheTop) {
  const std::string dir = temp_dir("stlgrid");
  struct Case {
    double x0, a, b, pixel;
  };
  for (const Case& c :
       {Case{1.025, 9.95, 9.95, 0.05}, Case{1.03125, 99.9375, 3.3, 0.05}, Case{0, 4.03, 3.01, 0.1}}) {
    const std::string path = dir + "/box.stl";
    write_file_atomic(path, binary_stl(box_at(c.x0, c.x0, 1.0, c.a, c.b, 3.0)));  // float32, as written
    const Surface s = load_surface(path, c.pixel);
    const HeightMap& m = s.map;
    SCOPED_TRACE(std::to_string(c.a) + " x " + std::to_string(c.b) + " mm at " + std::to_string(c.pixel));
    EXPECT_EQ(m.nx, static_cast<int>(std::ceil(c.a / c.pixel - 1e-3)));
    EXPECT_EQ(m.ny, static_cast<int>(std::ceil(c.b / c.pixel - 1e-3)));
    const auto [lo, hi] = m.z_range();
    EXPECT_NEAR(lo, 4.0, 1e-6);
    EXPECT_NEAR(hi, 4.0, 1e-6);
    // Centred: the map overhangs the extent by the same amount on both sides, under half a pixel.
    const double over_lo = c.x0 - m.origin_x_mm, over_hi = m.origin_x_mm + m.width_mm() - (c.x0 + c.a);
    EXPECT_NEAR(over_lo, over_hi, 1e-5);
    EXPECT_GE(over_lo, -1e-5);
    EXPECT_LT(over_lo, 0.5 * c.pixel);
    EXPECT_GT(m.x_mm(0), c.x0 - 1e-6);
    EXPECT_LT(m.x_mm(m.nx - 1), c.x0 + c.a + 1e-6);
    EXPECT_LT(m.y_mm(m.ny - 1), c.x0 + c.b + 1e-6);
  }
}

TEST(Stl, RasterisesTheTopOfAClosedBox) {
  const std::string dir = temp_dir("stl");
  for (bool binary : {false, true}) {
    const std::string path = dir + (binary ? "/box_b.stl" : "/box_a.stl");
    write_file_atomic(path, binary ? binary_stl(box(4, 3, 2.5)) : ascii_stl(box(4, 3, 2.5)));
    const Surface s = load_surface(path, 0.1);
    EXPECT_EQ(s.map.nx, 40);
    EXPECT_EQ(s.map.ny, 30);
    for (float z : s.map.z_mm) EXPECT_NEAR(z, 2.5, 1e-6);
  }
}

TEST(Stl, EmptyOpenAndNonManifoldMeshesAreErrors) {
  const std::string dir = temp_dir("stlbad");
  write_file_atomic(dir + "/empty.stl", "");
  EXPECT_THROW(load_surface(dir + "/empty.stl"), Error);
  write_file_atomic(dir + "/none.stl", "solid x\nendsolid x\n");
  EXPECT_THROW(load_surface(dir + "/none.stl"), Error);
  auto open = box(4, 3, 2);
  open.pop_back();
  write_file_atomic(dir + "/open.stl", ascii_stl(open));
  try {
    load_surface(dir + "/open.stl");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFormat);
    EXPECT_NE(std::string(e.what()).find("open"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("edge"), std::string::npos) << e.what();
  }
  auto twice = box(4, 3, 2);
  twice.push_back(twice[2]);  // a third triangle on an edge
  twice.push_back(twice[3]);
  try {
    check_manifold(twice, "twice");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("non-manifold"), std::string::npos) << e.what();
  }
}

TEST(Surface, ReadsTheLensJsonHeightmapField) {
  const std::string dir = temp_dir("lens");
  HeightMap m(20, 10, 0.25, -2.5, -1.25, 3.0f);
  m.at(3, 4) = 3.5f;
  write_heightmap_exr(dir + "/heightmap.exr", m);
  write_file_atomic(dir + "/lens.json",
                    R"({"format": "appfab.lens", "version": 1, "heightmap": "heightmap.exr"})");
  const Surface s = load_surface(dir + "/lens.json", 0.05, 0.25);  // at its own pixel
  EXPECT_EQ(s.map.nx, 20);
  EXPECT_DOUBLE_EQ(s.map.origin_x_mm, -2.5);
  EXPECT_FLOAT_EQ(s.map.at(3, 4), 3.5f);
  // By default a lens is refined to 0.05 mm over the span of its vertices (sample centres).
  const Surface fine = load_surface(dir + "/lens.json");
  EXPECT_NEAR(fine.map.pixel_mm, 0.05, 1e-12);
  EXPECT_EQ(fine.map.nx, 96);                       // (20 - 1) * 5 + 1
  EXPECT_NEAR(fine.map.x_mm(15), m.x_mm(3), 1e-9);  // original samples kept
  EXPECT_FLOAT_EQ(fine.map.at(15, 20), 3.5f);
  // The reader's messages name the file and the field (appfab/io/json_fields.h). CAM takes only
  // the height map's name from a lens.json: it has no number to be NaN.
  const std::string bad = dir + "/bad.json";
  write_file_atomic(bad, R"({"format": "appfab.lens", "version": 1})");
  EXPECT_EQ(appfab::testing::error_of([&] { load_surface(bad); }), "'" + bad + "': heightmap: missing field");
  write_file_atomic(bad, R"({"format": "appfab.stl", "version": 1, "heightmap": "heightmap.exr"})");
  EXPECT_EQ(appfab::testing::error_of([&] { load_surface(bad); }),
            "'" + bad + "': format: 'appfab.stl' is not 'appfab.lens'");
  write_file_atomic(bad, R"({"format": "appfab.lens", "version": 3, "heightmap": "heightmap.exr"})");
  EXPECT_EQ(appfab::testing::error_of([&] { load_surface(bad); }),
            "'" + bad + "': version: 3 is newer than this build reads (2); update appfab");
  write_file_atomic(bad, R"({"format": "appfab.lens", "version": 1, "heightmap": 7})");
  EXPECT_EQ(appfab::testing::error_of([&] { load_surface(bad); }),
            "'" + bad + "': heightmap: must be a string, got number 7");
  EXPECT_THROW(load_surface(dir + "/x.obj"), Error);
}

}  // namespace
}  // namespace appfab::cam

namespace appfab::cam {
namespace {

TEST(Refine, ReproducesPlanesKeepsSamplesAndSplitsCellsOnTheLensDiagonal) {
  HeightMap plane(5, 4, 1.0, -0.5, -0.5);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 5; ++i) plane.at(i, j) = static_cast<float>(2 + 0.3 * i - 0.2 * j);
  const HeightMap fine = refine_triangulated(plane, 10);
  EXPECT_EQ(fine.nx, 41);
  EXPECT_EQ(fine.ny, 31);
  EXPECT_NEAR(fine.x_mm(0), 0.0, 1e-12);  // the first original sample centre
  EXPECT_NEAR(fine.x_mm(40), 4.0, 1e-12);
  for (int j = 0; j < fine.ny; ++j)
    for (int i = 0; i < fine.nx; ++i)
      EXPECT_NEAR(fine.at(i, j), 2 + 0.3 * fine.x_mm(i) - 0.2 * fine.y_mm(j), 1e-5);
  // One cell, (0,1) and (1,0) high: z = x + y below the diagonal, 2 - x - y above it.
  HeightMap cell(2, 2, 1.0, -0.5, -0.5);
  cell.at(0, 1) = cell.at(1, 0) = 1.f;
  const HeightMap r = refine_triangulated(cell, 10);
  for (int j = 0; j < r.ny; ++j)
    for (int i = 0; i < r.nx; ++i)
      EXPECT_NEAR(r.at(i, j), 1 - std::abs(r.x_mm(i) + r.y_mm(j) - 1), 1e-5) << i << "," << j;
  EXPECT_THROW(refine_triangulated(cell, 0), Error);
}

TEST(Crop, KeepsTheWindowsSamplesInTheDesignFrameAndNamesABadWindow) {
  HeightMap m(10, 8, 0.5, -1.0, 2.0);
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) m.at(i, j) = static_cast<float>(100 * j + i);
  // Sample centres x = -0.75 + 0.5 i, y = 2.25 + 0.5 j: the window takes i = 2..5, j = 1..3.
  const HeightMap c = crop_surface(m, 0.0, 2.6, 1.8, 3.9);
  ASSERT_EQ(c.nx, 4);
  ASSERT_EQ(c.ny, 3);
  EXPECT_DOUBLE_EQ(c.pixel_mm, 0.5);
  EXPECT_DOUBLE_EQ(c.x_mm(0), m.x_mm(2));
  EXPECT_DOUBLE_EQ(c.y_mm(0), m.y_mm(1));
  for (int j = 0; j < c.ny; ++j)
    for (int i = 0; i < c.nx; ++i) EXPECT_EQ(c.at(i, j), m.at(i + 2, j + 1));
  // Past the map's edge the samples are its floor (its lowest height, here sample (0, 0) = 0).
  const HeightMap e = crop_surface(m, -2.0, 5.0, -0.5, 9.0);  // i = -2..-1 (outside), 0; j = 6..7, 8..12
  ASSERT_EQ(e.nx, 3);
  ASSERT_EQ(e.ny, 8);
  EXPECT_DOUBLE_EQ(e.x_mm(0), m.origin_x_mm - 1.5 * m.pixel_mm);
  EXPECT_EQ(e.at(2, 0), m.at(0, 6));
  EXPECT_EQ(e.at(2, 1), m.at(0, 7));
  EXPECT_EQ(e.at(0, 0), 0.0f);
  EXPECT_EQ(e.at(2, 2), 0.0f);
  EXPECT_EQ(e.at(1, 7), 0.0f);
  EXPECT_THROW(crop_surface(m, 1.0, 2.0, 0.5, 3.0), Error);    // inverted
  EXPECT_THROW(crop_surface(m, 10.0, 2.0, 12.0, 3.0), Error);  // outside the map
  try {
    crop_surface(m, 10.0, 2.0, 12.0, 3.0);
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("holds no sample"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace appfab::cam
