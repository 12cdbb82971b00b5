#include "appfab/lens/example.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "appfab/core/error.h"

namespace appfab::lens {

namespace {
// Coverage of a pixel by an ellipse, 4×4 supersampled.
template <typename Inside>
void paint(ImageF& img, float value, Inside inside, double x0, double y0, double x1, double y1) {
  const int c0 = std::max(0, static_cast<int>(x0)), c1 = std::min(img.width - 1, static_cast<int>(x1) + 1);
  const int r0 = std::max(0, static_cast<int>(y0)), r1 = std::min(img.height - 1, static_cast<int>(y1) + 1);
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) {
      int hit = 0;
      for (int k = 0; k < 16; ++k)
        if (inside(c + (k % 4 + 0.5) / 4, r + (k / 4 + 0.5) / 4)) ++hit;
      if (hit) img.at(c, r) = img.at(c, r) * (1 - hit / 16.0f) + value * (hit / 16.0f);
    }
}
void ellipse(ImageF& img, float value, double cx, double cy, double rx, double ry, double angle = 0) {
  const double ca = std::cos(angle), sa = std::sin(angle);
  paint(
      img, value,
      [&](double x, double y) {
        const double u = ((x - cx) * ca + (y - cy) * sa) / rx, v = (-(x - cx) * sa + (y - cy) * ca) / ry;
        return u * u + v * v <= 1.0;
      },
      cx - std::max(rx, ry), cy - std::max(rx, ry), cx + std::max(rx, ry), cy + std::max(rx, ry));
}
}  // namespace

ImageF random_circles(int size, int count, std::uint64_t seed) {
  require(size >= 8 && size <= kMaxExampleSizePx, "example size", size, "must be in [8, 8192] pixels");
  require(count >= 0 && count <= 4 * kMaxExampleSizePx, "circle count", count, "must be in [0, 32768]");
  ImageF img(size, size, 1, 0.5f);
  std::mt19937_64 rng(seed);
  auto u = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (int k = 0; k < count; ++k) {
    const double r = size * (0.01 + 0.03 * u());
    const double cx = u() * size, cy = u() * size;
    ellipse(img, static_cast<float>(u()), cx, cy, r, r);
  }
  return img;
}

ImageF picture(int size) {
  require(size >= 8 && size <= kMaxExampleSizePx, "example size", size, "must be in [8, 8192] pixels");
  const double s = size;
  ImageF img(size, size, 1, 0.85f);
  ellipse(img, 0.1f, 0.25 * s, 0.22 * s, 0.13 * s, 0.13 * s);  // ears
  ellipse(img, 0.1f, 0.75 * s, 0.22 * s, 0.13 * s, 0.13 * s);
  ellipse(img, 0.97f, 0.5 * s, 0.55 * s, 0.36 * s, 0.32 * s);       // face
  ellipse(img, 0.08f, 0.36 * s, 0.5 * s, 0.07 * s, 0.11 * s, 0.5);  // eye patches
  ellipse(img, 0.08f, 0.64 * s, 0.5 * s, 0.07 * s, 0.11 * s, -0.5);
  ellipse(img, 0.95f, 0.37 * s, 0.48 * s, 0.025 * s, 0.025 * s);  // eyes
  ellipse(img, 0.95f, 0.63 * s, 0.48 * s, 0.025 * s, 0.025 * s);
  ellipse(img, 0.1f, 0.5 * s, 0.66 * s, 0.05 * s, 0.035 * s);  // nose
  ellipse(img, 0.35f, 0.5 * s, 0.76 * s, 0.09 * s, 0.02 * s);  // mouth
  return img;
}

}  // namespace appfab::lens
