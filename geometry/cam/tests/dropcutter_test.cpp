#include "appfab/cam/dropcutter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "appfab/core/error.h"

namespace appfab::cam {
namespace {

HeightMap sphere_map(double Rs, double half_mm, double p) {
  const int n = static_cast<int>(std::round(2 * half_mm / p));
  HeightMap m(n, n, p, -half_mm, -half_mm);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double r2 = m.x_mm(i) * m.x_mm(i) + m.y_mm(j) * m.y_mm(j);
      m.at(i, j) = static_cast<float>(std::sqrt(std::max(0.0, Rs * Rs - r2)));
    }
  return m;
}

// The contract, checked by brute force: no sample above the tool surface, and one touching it.
void expect_touch_no_gouge(const HeightMap& m, const Tool& t, double floor, double x, double y, double tip) {
  double closest = 1e9;
  const double R = t.radius_mm();
  for (int j = -40; j < m.ny + 40; ++j)
    for (int i = -40; i < m.nx + 40; ++i) {
      const double dx = m.x_mm(i) - x, dy = m.y_mm(j) - y, r = std::hypot(dx, dy);
      if (r > R) continue;
      const bool in = i >= 0 && j >= 0 && i < m.nx && j < m.ny;
      const double z = in ? m.at(i, j) : floor;
      const double gap = tip + t.profile_mm(r) - z;
      ASSERT_GE(gap, -2e-5) << "gouge at sample " << i << "," << j;
      closest = std::min(closest, gap);
    }
  EXPECT_LT(closest, 2e-5) << "the tool does not touch at " << x << "," << y;
}

TEST(DropCutter, FlatSurfaceGivesTheSurfaceHeightForEveryTool) {
  HeightMap m(40, 30, 0.1, 0, 0, 2.5f);
  for (const char* spec : {"flat:1", "ball:1", "vbit:30:0.1:1.5"}) {
    const DropCutter dc(m, parse_tool(spec), 2.5);
    // On a sample the tip is the surface; between samples the tool dips by its profile at the
    // nearest sample (the height map knows nothing between its samples).
    EXPECT_NEAR(dc.tip_at(m.x_mm(20), m.y_mm(15)), 2.5, 1e-6) << spec;
    EXPECT_NEAR(dc.tip_at(2.0, 1.5), 2.5 - dc.tool().profile_mm(std::hypot(0.05, 0.05)), 1e-6) << spec;
    for (double z : dc.line_x(m.y_mm(12), -5, 45)) EXPECT_NEAR(z, 2.5, 1e-6) << spec;
    for (double z : dc.line_x(1.53, 0, 39)) EXPECT_NEAR(z, 2.5 - dc.tool().profile_mm(0.02), 1e-6) << spec;
  }
}

TEST(DropCutter, BallOnSphereMatchesTheOffsetSurface) {
  // A ball of radius r on a sphere of radius Rs touches when its centre is at Rs + r from the
  // sphere's centre: tip = sqrt((Rs + r)^2 - d^2) - r. The sampled sphere lies on or below the true
  // one, so the height-map result may be lower by the sampling error only.
  const double Rs = 10, p = 0.05;
  const HeightMap m = sphere_map(Rs, 6, p);
  const Tool ball = parse_tool("ball:2");
  const DropCutter dc(m, ball, 0.0);
  for (double d : {0.0, 1.0, 2.5, 4.0}) {
    const double exact = std::sqrt((Rs + 1) * (Rs + 1) - d * d) - 1;
    const double got = dc.tip_at(d, 0.3);
    const double exact_y = std::sqrt((Rs + 1) * (Rs + 1) - d * d - 0.09) - 1;
    EXPECT_NEAR(got, exact_y, 2e-3) << d;
    EXPECT_LE(got, exact + 1e-6);
    expect_touch_no_gouge(m, ball, 0.0, d, 0.3, got);
  }
}

TEST(DropCutter, SteepWallHoldsTheVbitOffByItsCone) {
  // A vertical 3 mm step at x = 0 (samples at x >= 0.05 are high). A 90-degree V-bit with no flat
  // rises 1:1, so at a distance e from the first high sample its tip is at 3 - e.
  const double p = 0.1;
  HeightMap m(60, 20, p, -3, 0, 0.f);
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) m.at(i, j) = m.x_mm(i) > 0 ? 3.f : 0.f;
  const Tool v = parse_tool("vbit:90:0:4");
  const DropCutter dc(m, v, 0.0);
  for (double x : {-0.45, -1.05, -1.95}) {
    const double e = 0.05 - x;  // distance to the nearest high column, on the same row
    EXPECT_NEAR(dc.tip_at(x, m.y_mm(10)), 3 - e, 1e-6) << x;
    expect_touch_no_gouge(m, v, 0.0, x, m.y_mm(10), dc.tip_at(x, m.y_mm(10)));
  }
  // The wall is beyond the tool radius: the low floor, nearest sample 0.05 mm off the axis.
  EXPECT_NEAR(dc.tip_at(-2.5, m.y_mm(10)), -0.05, 1e-6);
}

TEST(DropCutter, FastLinesEqualTheGeneralPathOnRandomSurfaces) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  HeightMap m(50, 40, 0.07, 1.0, -2.0);
  for (float& z : m.z_mm) z = static_cast<float>(2 + u(rng));
  for (const char* spec : {"flat:0.5", "ball:0.8", "vbit:30:0.05:1.2"}) {
    const DropCutter dc(m, parse_tool(spec), 0.5);
    const double y = -2.0 + 17.3 * 0.07;
    const auto row = dc.line_x(y, -10, 59);
    for (int i = -10; i <= 59; i += 3) {
      EXPECT_NEAR(row[static_cast<std::size_t>(i + 10)], dc.tip_at(m.x_mm(i), y), 1e-5) << spec << " i " << i;
      expect_touch_no_gouge(m, dc.tool(), 0.5, m.x_mm(i), y, row[static_cast<std::size_t>(i + 10)]);
    }
    for (double sh : {0.021, -0.05, 0.069}) {  // shifted lines: toolpoints at x(i) + sh
      const auto shifted = dc.line_x(y, -3, 52, sh);
      for (int i = -3; i <= 52; i += 5)
        EXPECT_NEAR(shifted[static_cast<std::size_t>(i + 3)], dc.tip_at(m.x_mm(i) + sh, y), 1e-5)
            << spec << " " << sh;
    }
    const double x = 1.0 + 21.6 * 0.07;
    const auto col = dc.line_y(x, -4, 45);
    for (int j = -4; j <= 45; j += 4)
      EXPECT_NEAR(col[static_cast<std::size_t>(j + 4)], dc.tip_at(x, m.y_mm(j)), 1e-5) << spec << " j " << j;
  }
}

// tip_at skips tiles of samples by their maximum; it must give exactly what evaluating every sample
// within the radius gives (the padding at the floor included), on rough and on smooth steep surfaces,
// with the axis inside, near and outside the map's edges.
TEST(DropCutter, TileSkippingTipEqualsEveryTipBitForBit) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  HeightMap rough(61, 47, 0.05, -1.0, 0.5);
  for (float& z : rough.z_mm) z = static_cast<float>(3 * u(rng));
  HeightMap steep(61, 47, 0.05, -1.0, 0.5);  // facets: tilted planes with steps, up to 80 degrees
  for (int j = 0; j < steep.ny; ++j)
    for (int i = 0; i < steep.nx; ++i)
      steep.at(i, j) = static_cast<float>(10 + 5.67 * std::fmod(steep.x_mm(i) + 1.0, 0.4) + (j / 9) * 0.8);
  for (const HeightMap* m : {&rough, &steep})
    for (const char* spec : {"flat:0.6", "ball:1.0", "vbit:30:0.1:1.2", "vbit:60:0:2"})
      for (double floor : {-1.0, 20.0}) {
        const DropCutter dc(*m, parse_tool(spec), floor);
        const Profile prof = dc.tool().profile();
        const double R = dc.tool().radius_mm();
        for (int n = 0; n < 300; ++n) {
          const double x = -2.5 + 6.1 * u(rng), y = -0.8 + 5.3 * u(rng);
          double all = -std::numeric_limits<double>::infinity();
          for (int j = -60; j < m->ny + 60; ++j)
            for (int i = -60; i < m->nx + 60; ++i) {
              const double dx = m->x_mm(i) - x, dy = m->y_mm(j) - y, r2 = dx * dx + dy * dy;
              if (r2 > (R + 1e-6) * (R + 1e-6)) continue;  // samples at R count (up to 1 nm beyond)
              const bool in = i >= 0 && j >= 0 && i < m->nx && j < m->ny;
              all = std::max(all, (in ? static_cast<double>(m->at(i, j)) : floor) - prof(std::sqrt(r2)));
            }
          ASSERT_EQ(dc.tip_at(x, y), all) << spec << " at " << x << ", " << y;
        }
      }
}

// The rim margin (dropcutter.h): a single tall sample a hair beyond the radius holds the tip up at
// the rim's profile when it lies within the margin, in the point query and on raster lines alike,
// and is ignored beyond it; the default margin is 1 nm. A margin of a pixel or more is refused.
TEST(DropCutter, RimMarginTakesSamplesJustBeyondTheRadiusAtTheRimProfile) {
  HeightMap m(41, 41, 0.05, 0, 0, 1.0f);
  m.at(20, 20) = 5.0f;  // at (1.025, 1.025)
  const double R = 0.5, margin = 6.26e-4;
  for (const char* spec : {"ball:1.0", "vbit:30:0.1:1.0", "flat:1.0"}) {
    const Tool t = parse_tool(spec);
    const DropCutter tight(m, t, 1.0), wide(m, t, 1.0, margin);
    EXPECT_EQ(tight.rim_margin_mm(), DropCutter::kDefaultRimMarginMm);
    const double rim = 5.0 - t.profile_mm(R);
    const double y = m.y_mm(20);
    for (double beyond : {0.0, 0.5e-6, 1e-4, 6e-4}) {
      const double x = m.x_mm(20) - R - beyond;
      EXPECT_NEAR(wide.tip_at(x, y), rim, 1e-6) << spec << " " << beyond;
      // Raster line: toolpoints at x(i) + shift, one of them at x.
      const double shift = x - m.x_mm(10);
      EXPECT_NEAR(wide.line_x(y, 10, 10, shift)[0], rim, 1e-5) << spec << " " << beyond;
      if (beyond > 1e-6) {
        EXPECT_NEAR(tight.tip_at(x, y), 1.0, 1e-6) << spec << " " << beyond;
      }
    }
    EXPECT_NEAR(wide.tip_at(m.x_mm(20) - R - 7e-4, y), 1.0, 1e-6) << spec;
  }
  EXPECT_THROW(DropCutter(m, parse_tool("ball:1.0"), 1.0, 0.05), Error);
  EXPECT_THROW(DropCutter(m, parse_tool("ball:1.0"), 1.0, -1e-3), Error);
}

TEST(DropCutter, RejectsAnInvalidMap) {
  HeightMap m(4, 4, 0.1);
  m.z_mm[3] = std::nanf("");
  EXPECT_THROW(DropCutter(m, parse_tool("ball:1"), 0), Error);
}

}  // namespace
}  // namespace appfab::cam
