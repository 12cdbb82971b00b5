// The forward model, spec §4.2: eye → refracting top surface → slab → flat bottom → source plane.
#include "appfab/lens/simulate.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/core/parallel.h"
#include "appfab/core/progress.h"
#include "appfab/lens/rough.h"

namespace appfab::lens {

void SimulateOptions::validate() const {
  require(width_px >= 1 && width_px <= 16384, "view width_px", width_px, "must be in [1, 16384]");
  require(height_px >= 1 && height_px <= 16384, "view height_px", height_px, "must be in [1, 16384]");
  require(supersample >= 1 && supersample <= 16, "supersample", supersample, "must be in [1, 16]");
  require(pupil_samples >= 1 && pupil_samples <= 4096, "pupil_samples", pupil_samples,
          "must be in [1, 4096]");
  require(std::isfinite(pupil_mm) && pupil_mm >= 0, "pupil_mm", pupil_mm, "must be >= 0");
  require(threads >= 0 && threads <= 1024, "threads", threads, "must be in [0, 1024]");
  require(std::isfinite(roughness_alpha) && roughness_alpha >= 0 && roughness_alpha <= 1, "roughness_alpha",
          roughness_alpha, "must be in [0, 1]");
  require(rough_samples >= 1 && rough_samples <= 4096, "rough_samples", rough_samples,
          "must be in [1, 4096]");
}

namespace {
double lookup(const ImageF& src, double col, double row) {
  const int c0 = static_cast<int>(std::floor(col)), r0 = static_cast<int>(std::floor(row));
  const double fc = col - c0, fr = row - r0;
  auto px = [&](int c, int r) -> double {
    if (c < 0 || r < 0 || c >= src.width || r >= src.height) return 0.0;
    return src.data[static_cast<std::size_t>(r) * src.width + c];
  };
  return (1 - fr) * ((1 - fc) * px(c0, r0) + fc * px(c0 + 1, r0)) +
         fr * ((1 - fc) * px(c0, r0 + 1) + fc * px(c0 + 1, r0 + 1));
}
}  // namespace

SimulateResult simulate_view(const LensSurface& surface, const ImageF& source,
                             const SimulateOptions& options) {
  options.validate();
  surface.setup.validate();
  require(!source.empty() && source.channels == 1,
          "simulate_view: the source must be a non-empty gray image");
  require(surface.samples >= 2 &&
              surface.z_mm.size() == static_cast<std::size_t>(surface.samples) * surface.samples,
          "simulate_view: the surface is empty");
  const LensSetup& setup = surface.setup;
  const SourcePlacement place = place_source(setup, source.width, source.height);
  const Vec3 eye = eye_position(setup);
  // Pupil points: a Vogel (golden-angle) spiral, equal-area stratified, rotated by a seeded angle.
  std::vector<Vec3> pupil;
  if (options.pupil_samples == 1 || options.pupil_mm == 0) {
    pupil.push_back(eye);
  } else {
    std::mt19937_64 rng(options.seed);
    const double rot = static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2 * std::numbers::pi;
    const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
    for (int k = 0; k < options.pupil_samples; ++k) {
      const double r = 0.5 * options.pupil_mm * std::sqrt((k + 0.5) / options.pupil_samples);
      const double a = rot + k * golden;
      pupil.push_back(eye + Vec3(r * std::cos(a), r * std::sin(a), 0));
    }
  }
  SimulateResult result;
  result.view = ImageF(options.width_px, options.height_px, 1);
  std::atomic<int> next{0};
  std::atomic<std::uint64_t> lost{0};
  Progress progress("lens: simulate rows", static_cast<std::uint64_t>(options.height_px));
  auto worker = [&]() {
    for (int v; (v = next.fetch_add(1)) < options.height_px;) {
      std::uint64_t lost_row = 0;
      // One engine per row, seeded by (seed, row): the view does not depend on the thread count.
      std::mt19937_64 rng(options.seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(v));
      const int k = options.supersample;
      for (int u = 0; u < options.width_px; ++u) {
        double acc = 0;
        for (int sy = 0; sy < k; ++sy)
          for (int sx = 0; sx < k; ++sx) {
            const double x = (u + (sx + 0.5) / k) * setup.lens_mm / options.width_px;
            const double y = setup.lens_mm - (v + (sy + 0.5) / k) * setup.lens_mm / options.height_px;
            const Vec3 p(x, y, surface.height_at(x, y));
            const Vec3 n = surface.normal_at(x, y);
            for (const Vec3& e : pupil) {
              double qx, qy, tr;
              if (options.roughness_alpha > 0) {
                // GGX rough refraction (rough.h): the mean of rough_samples weighted samples.
                const Vec3 d = (p - e).normalized();
                double sum = 0;
                for (int s = 0; s < options.rough_samples; ++s) {
                  Vec3 t;
                  double w;
                  const double u1 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
                  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
                  if (!rough_refract(d, n, options.roughness_alpha, 1.0, setup.ior, u1, u2, options.fresnel,
                                     &t, &w) ||
                      !glass_to_source(p, t, setup, options.fresnel, &qx, &qy, &tr))
                    continue;
                  sum += w * tr * lookup(source, place.col_of(qx), place.row_of(qy));
                }
                acc += sum / options.rough_samples;
                continue;
              }
              if (!trace_to_source(e, p, n, setup, options.fresnel, &qx, &qy, &tr)) {
                ++lost_row;
                continue;
              }
              acc += tr * lookup(source, place.col_of(qx), place.row_of(qy));
            }
          }
        result.view.data[static_cast<std::size_t>(v) * options.width_px + u] =
            static_cast<float>(acc / (pupil.size() * k * k));
      }
      lost += lost_row;
      progress.advance();
    }
  };
  run_on_threads(options.threads, worker);
  progress.finish();
  result.lost_fraction =
      static_cast<double>(lost.load()) / (static_cast<double>(options.width_px) * options.height_px *
                                          pupil.size() * options.supersample * options.supersample);
  return result;
}

namespace {
void check_pair(const ImageF& a, const ImageF& b, const char* what) {
  require(!a.empty() && a.channels == 1 && b.channels == 1,
          std::string(what) + ": gray, non-empty images needed");
  require(a.width == b.width && a.height == b.height,
          std::string(what) + ": images differ in size (" + std::to_string(a.width) + "x" +
              std::to_string(a.height) + " vs " + std::to_string(b.width) + "x" + std::to_string(b.height) +
              ")");
}
}  // namespace

double psnr_db(const ImageF& a, const ImageF& b) {
  check_pair(a, b, "psnr_db");
  double se = 0;
  for (std::size_t k = 0; k < a.data.size(); ++k) {
    const double d = static_cast<double>(a.data[k]) - b.data[k];
    se += d * d;
  }
  const double mse = se / a.data.size();
  if (mse == 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(1.0 / mse);
}

double ssim(const ImageF& a, const ImageF& b) {
  check_pair(a, b, "ssim");
  // Wang, Bovik, Sheikh, Simoncelli 2004, "Image quality assessment: from error visibility to
  // structural similarity": Gaussian window 11×11, σ = 1.5, C1 = (0.01 L)², C2 = (0.03 L)², L = 1.
  constexpr int kR = 5;
  constexpr double kC1 = 0.01 * 0.01, kC2 = 0.03 * 0.03;
  double w[2 * kR + 1], ws = 0;
  for (int k = -kR; k <= kR; ++k) ws += w[k + kR] = std::exp(-k * k / (2 * 1.5 * 1.5));
  for (double& x : w) x /= ws;
  const int W = a.width, H = a.height;
  if (W < 2 * kR + 1 || H < 2 * kR + 1) {
    // Too small for the window: one global window.
    double ma = 0, mb = 0;
    for (std::size_t k = 0; k < a.data.size(); ++k) ma += a.data[k], mb += b.data[k];
    ma /= a.data.size();
    mb /= a.data.size();
    double va = 0, vb = 0, cov = 0;
    for (std::size_t k = 0; k < a.data.size(); ++k) {
      va += (a.data[k] - ma) * (a.data[k] - ma);
      vb += (b.data[k] - mb) * (b.data[k] - mb);
      cov += (a.data[k] - ma) * (b.data[k] - mb);
    }
    va /= a.data.size();
    vb /= a.data.size();
    cov /= a.data.size();
    return ((2 * ma * mb + kC1) * (2 * cov + kC2)) / ((ma * ma + mb * mb + kC1) * (va + vb + kC2));
  }
  // Separable filtering of a, b, a², b², ab: horizontal pass then vertical, valid region only.
  const int ow = W - 2 * kR, oh = H - 2 * kR;
  std::vector<double> h(static_cast<std::size_t>(5) * ow * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < ow; ++x) {
      double s[5] = {0, 0, 0, 0, 0};
      for (int k = 0; k <= 2 * kR; ++k) {
        const double va = a.data[static_cast<std::size_t>(y) * W + x + k],
                     vb = b.data[static_cast<std::size_t>(y) * W + x + k];
        s[0] += w[k] * va;
        s[1] += w[k] * vb;
        s[2] += w[k] * va * va;
        s[3] += w[k] * vb * vb;
        s[4] += w[k] * va * vb;
      }
      for (int c = 0; c < 5; ++c) h[(static_cast<std::size_t>(c) * H + y) * ow + x] = s[c];
    }
  double total = 0;
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      double s[5] = {0, 0, 0, 0, 0};
      for (int k = 0; k <= 2 * kR; ++k)
        for (int c = 0; c < 5; ++c) s[c] += w[k] * h[(static_cast<std::size_t>(c) * H + y + k) * ow + x];
      const double ma = s[0], mb = s[1];
      const double va = s[2] - ma * ma, vb = s[3] - mb * mb, cov = s[4] - ma * mb;
      total += ((2 * ma * mb + kC1) * (2 * cov + kC2)) / ((ma * ma + mb * mb + kC1) * (va + vb + kC2));
    }
  return total / (static_cast<double>(ow) * oh);
}

}  // namespace appfab::lens
