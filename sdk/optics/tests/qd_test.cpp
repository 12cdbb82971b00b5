#include "appfab/optics/qd.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "../gauss_legendre.h"
#include "../qd_reference.h"
#include "appfab/core/error.h"
#include "appfab/optics/fresnel.h"

namespace appfab::optics {
namespace {

constexpr double kUnbounded = std::numeric_limits<double>::infinity();

struct Medium {
  double alpha, sigma_t, eta;
  double sigma_a() const { return (1 - alpha) * sigma_t; }
  double D() const { return (2 * sigma_a() + alpha * sigma_t) / (3 * sigma_t * sigma_t); }
  double sigma_tr() const { return std::sqrt(sigma_a() / D()); }
  double zb() const { return 2 * boundary_a(eta) * D(); }
  double c_phi() const { return (1 - fresnel_moment_2c1(eta)) / 4; }
  double c_e() const { return (1 - fresnel_moment_3c2(eta)) / 2; }
};

// Independent reference: the extended-source Grosjean dipole (note §2, Habel et al. 2013 eq. 26/27)
// integrated over source depth by composite Gauss-Legendre on geometric panels.
double dipole_reference(const Medium& m, double r) {
  const double D = m.D(), s = m.sigma_tr(), zb = m.zb();
  const auto gl = gauss_legendre(16);
  double sum = 0;
  double a = 0;
  double b = 1e-5 / m.sigma_t;
  while (a < 60 / m.sigma_t) {
    for (std::size_t q = 0; q < gl.x.size(); ++q) {
      const double z = a + (b - a) * gl.x[q];
      const double w = (b - a) * gl.w[q];
      const double dr = std::hypot(r, z), dv = std::hypot(r, z + 2 * zb);
      const double phi = (std::exp(-s * dr) / dr - std::exp(-s * dv) / dv) / (4 * M_PI * D);
      const double E = (z * (1 + s * dr) * std::exp(-s * dr) / (dr * dr * dr) +
                        (z + 2 * zb) * (1 + s * dv) * std::exp(-s * dv) / (dv * dv * dv)) /
                       (4 * M_PI);
      const double Q = m.alpha * m.sigma_t * std::exp(-m.sigma_t * z);
      sum += w * Q * m.alpha * (m.c_phi() * phi + m.c_e() * E);
    }
    a = b;
    b *= 1.3;
  }
  return sum;
}

// Closed-form total of the same model (note §2, "Its total has a closed form").
double dipole_total(const Medium& m) {
  const double D = m.D(), s = m.sigma_tr(), zb = m.zb();
  return m.alpha * m.alpha * m.sigma_t / (m.sigma_t + s) *
         (m.c_phi() * (1 - std::exp(-2 * s * zb)) / (2 * D * s) + m.c_e() * (1 + std::exp(-2 * s * zb)) / 2);
}

TEST(QuantizedDiffusion, SemiInfiniteTotalMatchesClosedForm) {
  for (const Medium m : {Medium{0.990099, 1.01, 1.4}, Medium{0.9, 1.0, 1.41}, Medium{0.99999, 2.0, 1.41},
                         Medium{0.5, 3.0, 1.41}, Medium{0.999, 0.5, 1.0}}) {
    const double qd = qd_total(m.alpha, m.sigma_t, m.eta, kUnbounded);
    EXPECT_NEAR(qd / dipole_total(m) - 1, 0, 5e-4) << m.alpha << " " << m.sigma_t << " " << m.eta;
  }
}

TEST(QuantizedDiffusion, SemiInfiniteProfileMatchesExtendedSourceDipole) {
  const Medium m1{0.990099, 1.01, 1.4};  // note §4.1 medium, sigma_tr = 0.173/mm
  const std::vector<double> r1 = {0.2, 1.0, 5.0, 10.0, 20.0};
  const std::vector<double> qd1 = qd_profile(m1.alpha, m1.sigma_t, m1.eta, kUnbounded, r1);
  for (std::size_t i = 0; i < r1.size(); ++i) {
    EXPECT_NEAR(qd1[i] / dipole_reference(m1, r1[i]) - 1, 0, 1e-3) << "r = " << r1[i];
    EXPECT_NEAR(qd_profile(m1.alpha, m1.sigma_t, m1.eta, kUnbounded, r1[i]), qd1[i], 1e-15 * qd1[i]);
  }
  const Medium m2{0.9, 1.0, 1.41};  // sigma_tr = 0.52/mm; fitting range up to sigma_tr r ~ 5
  for (double r : {0.5, 1.0, 3.0, 6.0}) {
    EXPECT_NEAR(qd_profile(m2.alpha, m2.sigma_t, m2.eta, kUnbounded, r) / dipole_reference(m2, r) - 1, 0,
                2e-3)
        << "r = " << r;
  }
}

TEST(QuantizedDiffusion, SlabTotalsMatchOneDimensionalExactSolution) {
  // Note §4.4: alpha = 0.99, sigma_t = 1/mm, eta = 1.41 top and bottom; "1-D exact R" column.
  const double d[] = {0.1, 0.5, 2.0, 10.0};
  const double exact[] = {0.04526, 0.18657, 0.42967, 0.59982};
  for (int i = 0; i < 4; ++i) {
    const double r = qd_total(0.99, 1.0, 1.41, d[i]);
    EXPECT_NEAR(r / exact[i] - 1, 0, 1e-3) << "d = " << d[i];
  }
  // A thick slab converges to the semi-infinite medium.
  const double thick = qd_total(0.9, 1.0, 1.41, 200.0), inf = qd_total(0.9, 1.0, 1.41, kUnbounded);
  EXPECT_NEAR(thick / inf - 1, 0, 1e-6);
  const double p_thick = qd_profile(0.9, 1.0, 1.41, 200.0, 2.0),
               p_inf = qd_profile(0.9, 1.0, 1.41, kUnbounded, 2.0);
  EXPECT_NEAR(p_thick / p_inf - 1, 0, 1e-6);
  // Thinner slabs reflect less, and the profile stays positive.
  EXPECT_LT(qd_total(0.99, 1.0, 1.41, 1.0), qd_total(0.99, 1.0, 1.41, 2.0));
  for (double r : {0.0, 0.5, 3.0, 10.0}) EXPECT_GT(qd_profile(0.99, 1.0, 1.41, 0.1, r), 0.0);
}

TEST(QuantizedDiffusion, JetDerivativesMatchCentralDifferences) {
  using J = ceres::Jet<double, 2>;
  for (double d : {kUnbounded, 1.5}) {
    for (double r : {0.5, 3.0}) {
      const double a0 = 0.98, s0 = 1.3, h = 1e-6;
      const J R = qd_profile(J(a0, 0), J(s0, 1), 1.41, d, r);
      const double da = (qd_profile(a0 + h, s0, 1.41, d, r) - qd_profile(a0 - h, s0, 1.41, d, r)) / (2 * h);
      const double ds = (qd_profile(a0, s0 + h, 1.41, d, r) - qd_profile(a0, s0 - h, 1.41, d, r)) / (2 * h);
      EXPECT_NEAR(R.a, qd_profile(a0, s0, 1.41, d, r), 1e-15);
      EXPECT_NEAR(R.v[0] / da - 1, 0, 1e-5) << "d = " << d << " r = " << r;
      EXPECT_NEAR(R.v[1] / ds - 1, 0, 1e-5) << "d = " << d << " r = " << r;
    }
  }
}

TEST(QuantizedDiffusion, ErfcxIsAccurateAcrossTheBranchSwitch) {
  // Continuity at the branch switch x = 2, known values, and the asymptotic series at large x.
  EXPECT_NEAR(detail::erfcx(2.0) / (std::exp(4.0) * std::erfc(2.0)) - 1, 0, 1e-14);
  for (double x : {2.5, 4.0, 6.0})
    EXPECT_NEAR(detail::erfcx(x) / (std::exp(x * x) * std::erfc(x)) - 1, 0, 1e-12);
  EXPECT_NEAR(detail::erfcx(0.0), 1.0, 1e-16);
  EXPECT_NEAR(detail::erfcx(1.0), 0.42758357615580700, 1e-15);  // Faddeeva w(i) = erfcx(1)
  const double x = 100, s = 1 / (2 * x * x);
  EXPECT_NEAR(detail::erfcx(x) * x * std::sqrt(M_PI), 1 - s + 3 * s * s - 15 * s * s * s, 1e-15);
}

// The fast path (image truncation by a proven bound, Cody erfcx, the run recurrence, hand-accumulated
// Jet derivatives) against the reference implementation (qd_reference.h: every image within 8
// standard deviations, continued-fraction erfcx, direct sums in Jets) over the brief's grid:
// alpha 0.9-0.99999, sigma_t 1-2000 /mm, d 0.5 mm - inf, r 0.05-20 mm (an equally spaced run, and
// irregular, repeated and unsorted radii). Values and both Jet derivatives agree to 1e-6 relative
// above an absolute floor of 1e-15 of the largest |value| (|derivative|) of the case: below it the
// reference is rounding noise itself (late slab Gaussians cancel between images to ~1e-16 of the
// early weights; the reference even returns negative R there).
TEST(QuantizedDiffusion, FastPathMatchesReferenceOverTheParameterGrid) {
  using J = ceres::Jet<double, 2>;
  std::vector<double> r;
  for (int i = 1; i <= 400; ++i) r.push_back(0.05 * i);
  for (double x : {0.0, 0.07, 0.3, 0.3, 2.0, 1.1, 7.77, 19.5, 0.05}) r.push_back(x);
  int cases = 0;
  for (double alpha : {0.9, 0.99, 0.999, 0.9999, 0.99999}) {
    for (double st : {1.0, 10.0, 100.0, 2000.0}) {
      for (double d : {0.5, 2.0, 5.0, 30.0, kUnbounded}) {
        const QdGaussians<J> fast = qd_gaussians(J(alpha, 0), J(st, 1), 1.41, d);
        const QdGaussians<J> ref = reference::qd_gaussians_reference(J(alpha, 0), J(st, 1), 1.41, d);
        ASSERT_EQ(fast.weight.size(), ref.weight.size());
        std::vector<J> got(r.size()), want(r.size());
        fast.profile(r, got.data());
        double scale[3] = {0, 0, 0};
        for (std::size_t i = 0; i < r.size(); ++i) {
          want[i] = reference::qd_profile_reference(ref, r[i]);
          scale[0] = std::max(scale[0], std::abs(want[i].a));
          for (int k = 0; k < 2; ++k) scale[k + 1] = std::max(scale[k + 1], std::abs(want[i].v[k]));
        }
        for (std::size_t i = 0; i < r.size(); ++i) {
          EXPECT_NEAR(got[i].a, want[i].a, 1e-6 * std::abs(want[i].a) + 1e-15 * scale[0])
              << "alpha " << alpha << " sigma_t " << st << " d " << d << " r " << r[i];
          for (int k = 0; k < 2; ++k)
            EXPECT_NEAR(got[i].v[k], want[i].v[k], 1e-6 * std::abs(want[i].v[k]) + 1e-15 * scale[k + 1])
                << "d/dp" << k << " alpha " << alpha << " sigma_t " << st << " d " << d << " r " << r[i];
        }
        // The double path gives the Jet path's values; totals agree like the weights.
        const std::vector<double> plain = qd_profile(alpha, st, 1.41, d, r);
        for (std::size_t i = 0; i < r.size(); ++i) EXPECT_NEAR(plain[i], got[i].a, 1e-14 * scale[0]);
        EXPECT_NEAR(fast.total().a, ref.total().a, 1e-10 * std::abs(ref.total().a));
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 100);
}

// Jets of other sizes take the other kernels of the radius sum (compile-time 3, run-time 6).
template <int N>
void expect_jet_size_matches_reference(double d) {
  using J = ceres::Jet<double, N>;
  std::vector<double> r;
  for (int i = 0; i < 40; ++i) r.push_back(0.5 + 0.25 * i);
  r.push_back(3.3);
  const J alpha(0.995, 0), st(1.3, N - 1);
  const QdGaussians<J> fast = qd_gaussians(alpha, st, 1.41, d);
  const QdGaussians<J> ref = reference::qd_gaussians_reference(alpha, st, 1.41, d);
  std::vector<J> got(r.size());
  fast.profile(r, got.data());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const J want = reference::qd_profile_reference(ref, r[i]);
    EXPECT_NEAR(got[i].a, want.a, 1e-9 * want.a) << "N " << N << " r " << r[i];
    for (int k = 0; k < N; ++k)
      EXPECT_NEAR(got[i].v[k], want.v[k], 1e-9 * std::abs(want.v[k]) + 1e-300) << "N " << N << " k " << k;
    const J one = fast(r[i]);  // the one-radius path
    EXPECT_NEAR(one.a, want.a, 1e-9 * want.a);
    for (int k = 0; k < N; ++k) EXPECT_NEAR(one.v[k], want.v[k], 1e-9 * std::abs(want.v[k]) + 1e-300);
  }
}
TEST(QuantizedDiffusion, OtherJetSizesMatchReference) {
  expect_jet_size_matches_reference<3>(5.0);
  expect_jet_size_matches_reference<6>(5.0);
  expect_jet_size_matches_reference<6>(kUnbounded);
}

TEST(QuantizedDiffusion, CodyErfcxMatchesTheContinuedFraction) {
  // Both branch switches of the rational approximations (0.46875, 4) and the whole range the kernels
  // use, against the 80-level continued fraction (x >= 2) and e^{x^2} erfc(x) (x < 2).
  for (double x = 0; x < 60; x += x < 6 ? 0.001 : 0.1) {
    const double want = reference::erfcx_cf(x);
    EXPECT_NEAR(detail::erfcx(x), want, 2e-15 * want) << "x = " << x;
  }
  for (double x : {0.46875, 4.0, 1e3, 1e6, 1e9}) {
    EXPECT_NEAR(detail::erfcx(x), reference::erfcx_cf(x), 2e-15 * reference::erfcx_cf(x)) << "x = " << x;
    EXPECT_NEAR(detail::erfcx(std::nextafter(x, 0.0)), detail::erfcx(x), 2e-15 * detail::erfcx(x));
  }
}

// The disk source against an independent 2-D midpoint quadrature over the disk (polar cells of equal
// area, 300 × 300) of the pencil-beam profile; derivatives against central differences.
TEST(QuantizedDiffusion, DiskSourceMatchesBruteForceAverageOverTheDisk) {
  struct Case {
    double albedo, sigma_t, d;
  };
  const double a = 0.5;
  for (const Case c : {Case{0.995, 10, 20}, Case{0.99, 1, 5}, Case{0.9, 12, 20}, Case{0.999, 2.2, 5}}) {
    const QdGaussians<double> g = qd_gaussians(c.albedo, c.sigma_t, 1.41, c.d);
    std::vector<double> r;
    for (int i = 0; i < 40; ++i) r.push_back(0.9 + 0.2 * i);  // the §3.4 radii, from 0.9 mm
    std::vector<double> disk(r.size());
    g.disk_profile(r, a, disk.data());
    for (std::size_t j = 0; j < r.size(); j += 8) {
      const int n = 300;
      double sum = 0;
      for (int i = 0; i < n; ++i) {
        const double rho = a * std::sqrt((i + 0.5) / n);
        for (int k = 0; k < n; ++k) {
          const double phi = std::numbers::pi * (k + 0.5) / n;
          sum += g(std::hypot(r[j] - rho * std::cos(phi), rho * std::sin(phi)));
        }
      }
      const double brute = sum / (double(n) * n);
      EXPECT_NEAR(disk[j] / brute, 1.0, 2e-6) << c.albedo << " " << c.sigma_t << " r " << r[j];
    }
    // Part of the disk is nearer than r: at 0.9 mm more light than the pencil beam's (a convex
    // profile); the pencil beam as the radius -> 0.
    std::vector<double> pencil(r.size()), tiny(r.size());
    g.profile(r, pencil.data());
    g.disk_profile(r, 1e-3, tiny.data());
    EXPECT_GT(disk[0], pencil[0]);
    for (std::size_t j = 0; j < r.size(); ++j) EXPECT_NEAR(tiny[j] / pencil[j], 1.0, 1e-5) << r[j];
    // Jets through the quadrature.
    using J = ceres::Jet<double, 2>;
    const QdGaussians<J> gj = qd_gaussians(J(c.albedo, 0), J(c.sigma_t, 1), 1.41, c.d);
    std::vector<J> dj(r.size());
    gj.disk_profile(r, a, dj.data());
    const double h = 1e-6 * c.sigma_t;
    const auto plus = qd_disk_profile(c.albedo, c.sigma_t + h, 1.41, c.d, a, r);
    const auto minus = qd_disk_profile(c.albedo, c.sigma_t - h, 1.41, c.d, a, r);
    for (std::size_t j = 0; j < r.size(); j += 13) {
      EXPECT_NEAR(dj[j].a, disk[j], 1e-14 * disk[j]);
      EXPECT_NEAR(dj[j].v[1], (plus[j] - minus[j]) / (2 * h), 1e-5 * std::abs(dj[j].v[1]) + 1e-300);
    }
  }
  // On the disk (r <= a; not a measured radius) the quadrature is coarser: at r = 0 the average is
  // 2/a^2 ∫_0^a R(t) t dt (a fine midpoint rule in t), to 1e-3.
  const QdGaussians<double> g = qd_gaussians(0.99, 1.0, 1.41, 10.0);
  std::vector<double> zero = {0.0}, at(1);
  g.disk_profile(zero, a, at.data());
  double ref = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double t = a * (i + 0.5) / n;
    ref += 2 / (a * a) * g(t) * t * a / n;
  }
  EXPECT_NEAR(at[0] / ref, 1.0, 1e-3);
  EXPECT_THROW(g.disk_profile(zero, -1.0, at.data()), Error);
}

TEST(QuantizedDiffusion, RejectsBadParameters) {
  EXPECT_THROW(qd_profile(1.0, 1.0, 1.41, kUnbounded, 1.0), Error);
  EXPECT_THROW(qd_profile(0.0, 1.0, 1.41, kUnbounded, 1.0), Error);
  EXPECT_THROW(qd_profile(0.9, -1.0, 1.41, kUnbounded, 1.0), Error);
  EXPECT_THROW(qd_profile(0.9, 1.0, 1.41, 0.0, 1.0), Error);
  EXPECT_THROW(qd_profile(0.9, 1.0, 0.0, kUnbounded, 1.0), Error);
  const std::vector<double> bad_r = {1.0, -2.0};
  EXPECT_THROW(qd_profile(0.9, 1.0, 1.41, kUnbounded, bad_r), Error);
  const std::vector<double> nan_r = {1.0, 2.0, 3.0, std::nan("")};
  EXPECT_THROW(qd_profile(0.9, 1.0, 1.41, 5.0, nan_r), Error);
}

}  // namespace
}  // namespace appfab::optics
