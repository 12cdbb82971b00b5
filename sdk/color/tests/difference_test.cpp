// CIEDE2000 against the published test data of Sharma, Wu & Dalal (2005), Table 1 (data/ beside
// this file, with its citation), ΔE*ab, and the metamerism index.
#include "appfab/color/difference.h"

#include <gtest/gtest.h>

#include <cmath>

#include "appfab/color/cie.h"
#include "appfab/color/spectrum.h"
#include "appfab/core/error.h"

namespace appfab::color {
namespace {

TEST(Ciede2000, ReproducesAll34PairsOfSharmaWuDalalTable1) {
  std::FILE* f = std::fopen(APPFAB_COLOR_TEST_DATA "/ciede2000_sharma2005.csv", "r");
  ASSERT_NE(f, nullptr);
  char line[512];
  int pairs = 0;
  while (std::fgets(line, sizeof line, f)) {
    if (line[0] == '#' || line[0] == 'p') continue;
    int pair = 0;
    double v[7];
    ASSERT_EQ(std::sscanf(line, "%d,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &pair, &v[0], &v[1], &v[2], &v[3], &v[4],
                          &v[5], &v[6]),
              8)
        << line;
    const Lab p{v[0], v[1], v[2]}, q{v[3], v[4], v[5]};
    EXPECT_NEAR(ciede2000(p, q), v[6], 1e-4) << "pair " << pair;
    EXPECT_NEAR(ciede2000(q, p), v[6], 1e-4) << "pair " << pair << " swapped";
    ++pairs;
  }
  std::fclose(f);
  EXPECT_EQ(pairs, 34);
}

TEST(Ciede2000, ZeroForEqualColoursIncludingGreys) {
  EXPECT_EQ(ciede2000({50, 0, 0}, {50, 0, 0}), 0.0);
  EXPECT_EQ(ciede2000({0, 0, 0}, {0, 0, 0}), 0.0);
  EXPECT_NEAR(ciede2000({61.3, 12.1, -40.2}, {61.3, 12.1, -40.2}), 0.0, 1e-12);
}

TEST(Ciede2000, RejectsNonPositiveParametricFactors) {
  EXPECT_THROW(ciede2000({50, 1, 1}, {50, 2, 2}, 0.0), Error);
  EXPECT_THROW(ciede2000({50, 1, 1}, {50, 2, 2}, 1.0, std::nan(""), 1.0), Error);
}

TEST(DeltaEab, IsTheEuclideanDistance) {
  EXPECT_DOUBLE_EQ(delta_e_ab({50, 3, 4}, {50, 0, 0}), 5.0);
  EXPECT_DOUBLE_EQ(delta_e_ab({62, 3, 4}, {50, 0, 0}), 13.0);
}

TEST(Metamerism, IdenticalSamplesHaveIndexZero) {
  const auto grid = wavelength_grid(400, 700, 10);
  const auto d65 = tristimulus_weights(illuminant("D65"), grid),
             a = tristimulus_weights(illuminant("A"), grid);
  std::vector<double> r(grid.size());
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = 0.3 + 0.2 * std::sin(grid[i] / 40.0);
  const MetamerismReport m = metamerism_index(r, r, d65, a);
  EXPECT_NEAR(m.delta_e00_reference, 0.0, 1e-12);
  EXPECT_NEAR(m.index, 0.0, 1e-12);
}

TEST(Metamerism, AMetamericPairUnderD65DiffersUnderA) {
  // r2 = r1 + n with n in the null space of the D65 weights: the same XYZ under D65 by construction.
  const auto grid = wavelength_grid(400, 700, 10);
  const auto d65 = tristimulus_weights(illuminant("D65"), grid),
             a = tristimulus_weights(illuminant("A"), grid);
  std::vector<double> r1(grid.size()), n(grid.size());
  for (std::size_t i = 0; i < r1.size(); ++i) {
    r1[i] = 0.4;
    n[i] = 0.1 * std::sin((grid[i] - 400.0) / 300.0 * 6.0 * M_PI);
  }
  // Project n off the three weight vectors (Gram–Schmidt against wx, wy, wz).
  std::vector<std::vector<double>> w{d65.wx, d65.wy, d65.wz};
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t l = 0; l < k; ++l) {
      double dot = 0, nn = 0;
      for (std::size_t i = 0; i < grid.size(); ++i) dot += w[k][i] * w[l][i], nn += w[l][i] * w[l][i];
      for (std::size_t i = 0; i < grid.size(); ++i) w[k][i] -= dot / nn * w[l][i];
    }
  for (const auto& wk : w) {
    double dot = 0, nn = 0;
    for (std::size_t i = 0; i < grid.size(); ++i) dot += n[i] * wk[i], nn += wk[i] * wk[i];
    for (std::size_t i = 0; i < grid.size(); ++i) n[i] -= dot / nn * wk[i];
  }
  std::vector<double> r2(grid.size());
  for (std::size_t i = 0; i < r2.size(); ++i) r2[i] = r1[i] + n[i];
  const MetamerismReport m = metamerism_index(r1, r2, d65, a);
  EXPECT_NEAR(m.delta_e00_reference, 0.0, 1e-9);
  EXPECT_GT(m.index, 0.5);                       // a visible mismatch under A
  EXPECT_NEAR(m.index, m.delta_e00_test, 1e-9);  // nothing to correct for an exact match
}

TEST(Metamerism, RejectsWeightsOnDifferentGrids) {
  const auto d65 = tristimulus_weights(illuminant("D65"), wavelength_grid(400, 700, 10));
  const auto a = tristimulus_weights(illuminant("A"), wavelength_grid(400, 700, 5));
  const std::vector<double> r(31, 0.5);
  EXPECT_THROW(metamerism_index(r, r, d65, a), Error);
}

}  // namespace
}  // namespace appfab::color
