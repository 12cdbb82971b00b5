// Camouflage texture synthesis, spec §4.4.2: Efros & Leung (1999) non-parametric sampling with
// Ashikhmin's (2001) coherent candidate set.
#include "appfab/lens/texture.h"

#include <cmath>
#include <limits>
#include <random>

#include "appfab/core/error.h"

namespace appfab::lens {

void TextureOptions::validate() const {
  require(window_px >= 3 && window_px <= 31 && window_px % 2 == 1, "texture window_px", window_px,
          "must be odd and in [3, 31]");
  require(random_candidates >= 0 && random_candidates <= 1024, "texture random_candidates", random_candidates,
          "must be in [0, 1024]");
}

void synthesize_texture(ImageF* image, const std::vector<std::uint8_t>& fill, const ImageF& exemplar,
                        const std::vector<std::uint8_t>& exemplar_valid, bool exemplar_is_image,
                        const TextureOptions& options) {
  options.validate();
  require(image && !image->empty() && image->channels == 1, "synthesize_texture: a gray image is needed");
  const int W = image->width, H = image->height;
  const std::size_t n = static_cast<std::size_t>(W) * H;
  require(fill.size() == n, "synthesize_texture: the fill mask must have one byte per image pixel");
  require(!exemplar.empty() && exemplar.channels == 1, "synthesize_texture: a gray exemplar is needed");
  const int EW = exemplar.width, EH = exemplar.height;
  const std::size_t en = static_cast<std::size_t>(EW) * EH;
  require(exemplar_valid.empty() || exemplar_valid.size() == en,
          "synthesize_texture: the exemplar mask must have one byte per exemplar pixel");
  if (exemplar_is_image)
    require(EW == W && EH == H, "synthesize_texture: an exemplar that is the image must have its size");
  const int r = options.window_px / 2;

  // Exemplar centres whose whole window is valid (a summed-area table of invalid pixels).
  std::vector<int> bad((static_cast<std::size_t>(EW) + 1) * (EH + 1), 0);
  for (int y = 0; y < EH; ++y)
    for (int x = 0; x < EW; ++x) {
      const int b = exemplar_valid.empty() ? 0 : exemplar_valid[static_cast<std::size_t>(y) * EW + x] == 0;
      bad[(y + 1) * (EW + 1) + x + 1] =
          b + bad[y * (EW + 1) + x + 1] + bad[(y + 1) * (EW + 1) + x] - bad[y * (EW + 1) + x];
    }
  std::vector<std::uint8_t> centre_ok(en, 0);
  std::vector<int> centres;
  for (int y = r; y + r < EH; ++y)
    for (int x = r; x + r < EW; ++x) {
      const int x0 = x - r, y0 = y - r, x1 = x + r + 1, y1 = y + r + 1;
      const int cnt = bad[y1 * (EW + 1) + x1] - bad[y0 * (EW + 1) + x1] - bad[y1 * (EW + 1) + x0] +
                      bad[y0 * (EW + 1) + x0];
      if (cnt == 0) {
        centre_ok[static_cast<std::size_t>(y) * EW + x] = 1;
        centres.push_back(y * EW + x);
      }
    }
  require(!centres.empty(), "synthesize_texture: the exemplar has no valid window of", options.window_px,
          "pixels");

  // Gaussian weights of the window (Efros & Leung: sigma = window / 6.4).
  const double sigma = options.window_px / 6.4;
  std::vector<double> g(static_cast<std::size_t>(options.window_px) * options.window_px);
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      g[(dy + r) * options.window_px + dx + r] = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));

  // Known pixels and their exemplar positions (-1: known but not from the exemplar).
  std::vector<std::uint8_t> known(n);
  std::vector<int> origin(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    known[k] = fill[k] == 0;
    if (known[k] && exemplar_is_image) origin[k] = static_cast<int>(k);
  }
  // Onion-peel order: breadth-first from the known pixels (8-neighbourhood).
  std::vector<int> order, frontier;
  std::vector<std::uint8_t> queued(n, 0);
  auto queue_neighbours = [&](int x, int y) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= W || yy >= H) continue;
        const std::size_t k = static_cast<std::size_t>(yy) * W + xx;
        if (fill[k] == 1 && !queued[k]) queued[k] = 1, frontier.push_back(static_cast<int>(k));
      }
  };
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (known[static_cast<std::size_t>(y) * W + x]) queue_neighbours(x, y);
  for (std::size_t head = 0; head < frontier.size(); ++head) {
    const int k = frontier[head];
    order.push_back(k);
    queue_neighbours(k % W, k / W);
  }
  // Fill pixels no known pixel reaches (a fill region with no known pixel at all): seeded start.
  for (std::size_t k = 0; k < n; ++k)
    if (fill[k] == 1 && !queued[k]) order.push_back(static_cast<int>(k));

  std::mt19937_64 rng(options.seed);
  std::vector<int> cand;
  std::vector<double> cost;
  for (const int k : order) {
    const int x = k % W, y = k / W;
    cand.clear();
    if (options.exhaustive) cand = centres;
    for (int dy = -r; dy <= r && !options.exhaustive; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= W || yy >= H) continue;
        const int o = origin[static_cast<std::size_t>(yy) * W + xx];
        if (o < 0) continue;
        const int cx = o % EW - dx, cy = o / EW - dy;  // the position that continues the neighbour
        if (cx < 0 || cy < 0 || cx >= EW || cy >= EH) continue;
        if (centre_ok[static_cast<std::size_t>(cy) * EW + cx]) cand.push_back(cy * EW + cx);
      }
    for (int t = 0; !options.exhaustive && (t < options.random_candidates || cand.empty()); ++t)
      cand.push_back(centres[static_cast<std::size_t>(rng() % centres.size())]);
    cost.assign(cand.size(), 0.0);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < cand.size(); ++c) {
      const int ex = cand[c] % EW, ey = cand[c] / EW;
      double s = 0, w = 0;
      for (int dy = -r; dy <= r; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= H) continue;
        for (int dx = -r; dx <= r; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= W || !known[static_cast<std::size_t>(yy) * W + xx]) continue;
          const double gw = g[(dy + r) * options.window_px + dx + r];
          const double d = image->data[static_cast<std::size_t>(yy) * W + xx] -
                           exemplar.data[static_cast<std::size_t>(ey + dy) * EW + ex + dx];
          s += gw * d * d;
          w += gw;
        }
      }
      cost[c] = w > 0 ? s / w : 0.0;
      best = std::min(best, cost[c]);
    }
    // Efros & Leung: a random choice among the candidates within (1 + 0.1) of the best.
    std::vector<int> good;
    for (std::size_t c = 0; c < cand.size(); ++c)
      if (cost[c] <= best * 1.1 + 1e-12) good.push_back(cand[c]);
    const int pick = good[static_cast<std::size_t>(rng() % good.size())];
    image->data[static_cast<std::size_t>(k)] = exemplar.data[static_cast<std::size_t>(pick)];
    origin[static_cast<std::size_t>(k)] = pick;
    known[static_cast<std::size_t>(k)] = 1;
  }
}

}  // namespace appfab::lens
