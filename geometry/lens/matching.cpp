// Facet–patch matching, spec §4.3.2, eq. 4.1.
#include "appfab/lens/matching.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <tuple>

#include "appfab/core/error.h"
#include "appfab/core/parallel.h"
#include "appfab/core/progress.h"

namespace appfab::lens {

void MatchingOptions::validate() const {
  require(tile_px >= 0 && tile_px <= 64, "tile_px", tile_px, "must be in [0, 64] (0: automatic)");
  require(!scales.empty(), "scales: at least one scale is needed");
  for (double s : scales)
    require(std::isfinite(s) && s >= 0.25 && s <= 4.0, "scale", s, "must be in [0.25, 4]");
  require(std::isfinite(smoothing_weight) && smoothing_weight >= 0, "smoothing_weight", smoothing_weight,
          "must be >= 0");
  require(keep >= 1 && keep <= 1024, "keep", keep, "must be in [1, 1024]");
  require(std::isfinite(accept_mse) && accept_mse >= 0, "accept_mse", accept_mse, "must be >= 0");
  require(threads >= 0 && threads <= 1024, "threads", threads, "must be in [0, 1024]");
  require(std::isfinite(window_dx_mm), "window_dx_mm", window_dx_mm, "must be finite");
  require(std::isfinite(window_dy_mm), "window_dy_mm", window_dy_mm, "must be finite");
}

namespace {

float bilinear(const ImageF& in, double x, double y, float outside) {
  // x, y in pixel-centre coordinates (centre of pixel k at k).
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto px = [&](int xx, int yy) -> double {
    if (xx < 0 || yy < 0 || xx >= in.width || yy >= in.height) return outside;
    return in.data[static_cast<std::size_t>(yy) * in.width + xx];
  };
  return static_cast<float>((1 - fy) * ((1 - fx) * px(x0, y0) + fx * px(x0 + 1, y0)) +
                            fy * ((1 - fx) * px(x0, y0 + 1) + fx * px(x0 + 1, y0 + 1)));
}

constexpr int kBlock = 32;  // offsets per register block (4 AVX2 / 8 SSE registers)

// acc[dy·wxp + dx] = Σ_r Σ_c tile[r·p + c] · src[(dy + r)·stride + c + dx]: the Σ T·S part of eq. 4.1
// for a wy × wx block of offsets (wxp = wx rounded up to kBlock; src must be readable that far).
// Each block of kBlock offsets accumulates over the whole tile in registers, vectorised along dx.
__attribute__((target_clones("avx2", "default"))) void correlate(const float* tile, int p, const float* src,
                                                                 std::ptrdiff_t stride, int wxp, int wy,
                                                                 float* acc) {
  for (int dy = 0; dy < wy; ++dy) {
    for (int dx0 = 0; dx0 < wxp; dx0 += kBlock) {
      float blk[kBlock] = {};
      for (int r = 0; r < p; ++r) {
        const float* srow = src + (dy + r) * stride + dx0;
        for (int c = 0; c < p; ++c) {
          const float t = tile[r * p + c];
          const float* s = srow + c;
          for (int k = 0; k < kBlock; ++k) blk[k] += t * s[k];
        }
      }
      float* a = acc + static_cast<std::ptrdiff_t>(dy) * wxp + dx0;
      for (int k = 0; k < kBlock; ++k) a[k] = blk[k];
    }
  }
}

// One row of eq. 4.1 scores: row[k] = max(0, Σ T² − 2·acc[k] + Σ S²) + λ·M_s, Σ S² over the p × p
// window at offset k from the summed-area table rows sat_top / sat_bot, M_s = 1/(m² − R_x² − R_y²)
// − 1/m² (m2r = m² − R_y², rx2[k] = R_x², inv_m2 = 1/m²; 1e30 where the denominator is ≤ 0).
// The division is done for every k (its result is discarded where the denominator is ≤ 0), so the
// loop vectorises (AVX2 clone: 4 doubles a step); every value is the same IEEE operation either way.
__attribute__((target_clones("avx2", "default"))) void score_row(
    int wx, int p, double t_sq, double m2r, double inv_m2, double lambda, const double* __restrict rx2,
    const double* __restrict sat_top, const double* __restrict sat_bot, const float* __restrict acc,
    float* __restrict row) {
  for (int k = 0; k < wx; ++k) {
    const double denom = m2r - rx2[k];
    const double inside = 1.0 / denom - inv_m2;
    const double ms = denom > 0 ? inside : 1e30;  // M_s
    const double s_sq = sat_bot[k + p] - sat_bot[k] - sat_top[k + p] + sat_top[k];
    const double d = t_sq - 2.0 * acc[k] + s_sq;
    const double md = 0.0 < d ? d : 0.0;  // eq. 4.1; = std::max(0.0, d)
    row[k] = static_cast<float>(md + lambda * ms);
  }
}

struct ScaledSource {
  double scale = 1, pitch_mm = 1;
  int pad = 0, radius = 0;
  ImageF img;
  std::vector<double> sat;  // summed-area table of img², (w+1)·(h+1)
};

struct Candidate {
  float score;
  int scale_index, dy, dx;
  bool operator<(const Candidate& o) const {
    return std::tie(score, scale_index, dy, dx) < std::tie(o.score, o.scale_index, o.dy, o.dx);
  }
};

}  // namespace

ImageF resample_area(const ImageF& in, double x0_px, double y0_px, double pitch_x_px, double pitch_y_px,
                     int width, int height, float outside) {
  require(!in.empty() && in.channels == 1, "resample_area: a non-empty gray image is needed");
  require(width > 0 && height > 0, "resample width", width, "must be > 0");
  require(pitch_x_px > 0 && pitch_y_px > 0, "resample pitch", pitch_x_px, "must be > 0");
  ImageF out(width, height, 1);
  const int kx = std::max(1, static_cast<int>(std::ceil(pitch_x_px - 1e-9)));
  const int ky = std::max(1, static_cast<int>(std::ceil(pitch_y_px - 1e-9)));
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      double sum = 0;
      for (int sy = 0; sy < ky; ++sy) {
        // input coords of the sub-sample, converted to pixel-centre coordinates (− 0.5)
        const double y = y0_px + (r + (sy + 0.5) / ky) * pitch_y_px - 0.5;
        for (int sx = 0; sx < kx; ++sx) {
          const double x = x0_px + (c + (sx + 0.5) / kx) * pitch_x_px - 0.5;
          sum += bilinear(in, x, y, outside);
        }
      }
      out.data[static_cast<std::size_t>(r) * width + c] = static_cast<float>(sum / (kx * ky));
    }
  }
  return out;
}

void require_same_size(const std::string& what, std::size_t k, const ImageF& image, const ImageF& first) {
  if (image.width == first.width && image.height == first.height) return;
  auto size = [](const ImageF& i) { return std::to_string(i.width) + "x" + std::to_string(i.height); };
  throw Error(ErrorCode::kInvalidArgument, what + " " + std::to_string(k) + ": " + size(image) +
                                               " differs from " + what + " 0 (" + size(first) + "): every " +
                                               what + " of one lens must have the same size");
}

MatchResult match_facets(const LensSetup& setup, const ImageF& source, const ImageF& target,
                         const MatchingOptions& options) {
  return match_pairs(setup, {{&source, &target}}, options);
}

MatchResult match_pairs(const LensSetup& setup, const std::vector<MatchPair>& pairs,
                        const MatchingOptions& options) {
  setup.validate();
  options.validate();
  require(!pairs.empty(), "match_pairs: at least one source/target pair is needed");
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    std::string pk;
    if (pairs.size() > 1) pk.append(1, ' ').append(std::to_string(k));
    require(pairs[k].source && !pairs[k].source->empty() && pairs[k].source->channels == 1,
            "match_facets: the source" + pk + " must be a non-empty gray image");
    require(pairs[k].target && !pairs[k].target->empty() && pairs[k].target->channels == 1,
            "match_facets: the target" + pk + " must be a non-empty gray image");
    // §4.3.6: every pair is scored at the same patch position, so all sources lie the same way
    // under the lens and all targets are cut into the same tiles.
    require_same_size("source", k, *pairs[k].source, *pairs[0].source);
    require_same_size("target", k, *pairs[k].target, *pairs[0].target);
  }
  const ImageF& source = *pairs[0].source;
  const ImageF& target = *pairs[0].target;
  const int n = setup.facets;
  require(target.width >= n && target.height >= n, "target width", target.width,
          "must be at least the facet count N");
  MatchResult result;
  result.facets = n;
  const int p = options.tile_px > 0 ? options.tile_px : std::clamp(target.width / n, 1, 16);
  result.tile_px = p;
  const int tp = n * p;
  const std::size_t np = pairs.size();
  for (const MatchPair& pair : pairs)
    result.targets.push_back(resample_area(*pair.target, 0, 0, static_cast<double>(target.width) / tp,
                                           static_cast<double>(target.height) / tp, tp, tp));
  result.target = result.targets[0];

  const SourcePlacement place = place_source(setup, source.width, source.height);
  const double facet_mm = setup.facet_mm();
  const double half_window_mm = 0.5 * setup.search_fraction * place.width_mm();
  const double m_px = setup.search_fraction * source.width;  // the search window m, source pixels
  const double lambda = static_cast<double>(p) * p * p * p * options.smoothing_weight;  // |P|²·w

  // scaled[k·np + pair]: scale k of the pair's source (all sources share the geometry).
  std::vector<ScaledSource> scaled(options.scales.size() * np);
  for (std::size_t k = 0; k < scaled.size(); ++k) {
    ScaledSource& ss = scaled[k];
    ss.scale = options.scales[k / np];
    ss.pitch_mm = facet_mm * ss.scale / p;
    ss.radius = static_cast<int>(std::floor(half_window_mm / ss.pitch_mm));
    ss.pad = ss.radius + p + kBlock + 1;  // room for the kernel's last register block
    const double pitch_px = ss.pitch_mm / place.pitch_mm;
    const int w = static_cast<int>(std::ceil(place.width_mm() / ss.pitch_mm)) + 2 * ss.pad;
    const int h = static_cast<int>(std::ceil(place.height_mm() / ss.pitch_mm)) + 2 * ss.pad;
    ss.img = resample_area(*pairs[k % np].source, -ss.pad * pitch_px, -ss.pad * pitch_px, pitch_px, pitch_px,
                           w, h, 0.0f);
    ss.sat.assign(static_cast<std::size_t>(w + 1) * (h + 1), 0.0);
    for (int v = 0; v < h; ++v) {
      double row = 0;
      for (int u = 0; u < w; ++u) {
        const double val = ss.img.data[static_cast<std::size_t>(v) * w + u];
        row += val * val;
        ss.sat[static_cast<std::size_t>(v + 1) * (w + 1) + u + 1] =
            ss.sat[static_cast<std::size_t>(v) * (w + 1) + u + 1] + row;
      }
    }
  }

  result.lists.assign(static_cast<std::size_t>(n) * n, {});
  std::atomic<int> next{0};
  std::atomic<std::uint64_t> evaluated{0};
  Progress progress("lens: facet-patch matching", static_cast<std::uint64_t>(n) * n);
  auto worker = [&]() {
    std::vector<float> tile(static_cast<std::size_t>(p) * p * np), acc, row, row_k;
    std::vector<double> rx2, t_sq(np);
    std::vector<Candidate> heap;
    for (int f; (f = next.fetch_add(1)) < n * n;) {
      const int i = f % n, j = f / n;
      for (std::size_t k = 0; k < np; ++k) {
        t_sq[k] = 0;
        for (int r = 0; r < p; ++r)
          for (int c = 0; c < p; ++c) {
            const float v = result.targets[k].data[static_cast<std::size_t>(j * p + r) * tp + i * p + c];
            tile[k * p * p + r * p + c] = v;
            t_sq[k] += static_cast<double>(v) * v;
          }
      }
      // The window centre: the facet centre moved by window_d{x,y}_mm (an eye off the lens axis).
      const double xc = (i + 0.5) * facet_mm + options.window_dx_mm,
                   yc = setup.lens_mm - (j + 0.5) * facet_mm + options.window_dy_mm;
      heap.clear();
      std::uint64_t count = 0;
      for (std::size_t si = 0; si < options.scales.size(); ++si) {
        const ScaledSource& ss = scaled[si * np];
        const double cu = (xc - place.x0_mm) / ss.pitch_mm + ss.pad - 0.5;
        const double cv = (place.y_top_mm - yc) / ss.pitch_mm + ss.pad - 0.5;
        const int u0 = static_cast<int>(std::lround(cu - 0.5 * (p - 1)));
        const int v0 = static_cast<int>(std::lround(cv - 0.5 * (p - 1)));
        const int rad = ss.radius, wx = 2 * rad + 1, wxp = (wx + kBlock - 1) / kBlock * kBlock;
        const std::size_t acc_size = static_cast<std::size_t>(wxp) * wx;
        acc.resize(acc_size * np);
        row.resize(static_cast<std::size_t>(wx));
        row_k.resize(static_cast<std::size_t>(wx));
        for (std::size_t k = 0; k < np; ++k) {
          const ScaledSource& sk = scaled[si * np + k];
          const float* src =
              sk.img.data.data() + static_cast<std::ptrdiff_t>(v0 - rad) * sk.img.width + (u0 - rad);
          correlate(tile.data() + k * p * p, p, src, sk.img.width, wxp, wx, acc.data() + k * acc_size);
        }
        // Patch centre of offset (dx, dy): q = c0 + (dx, −dy)·pitch; R in source pixels (M_s).
        const double qx0 = place.x0_mm + (u0 + 0.5 * (p - 1) - ss.pad + 0.5) * ss.pitch_mm;
        const double qy0 = place.y_top_mm - (v0 + 0.5 * (p - 1) - ss.pad + 0.5) * ss.pitch_mm;
        rx2.resize(static_cast<std::size_t>(wx));
        for (int dx = -rad; dx <= rad; ++dx) {
          const double rx = (qx0 + dx * ss.pitch_mm - xc) / place.pitch_mm;
          rx2[dx + rad] = rx * rx;
        }
        const int w1 = ss.img.width + 1;
        for (int dy = -rad; dy <= rad; ++dy) {
          const double ry = (qy0 - dy * ss.pitch_mm - yc) / place.pitch_mm;
          const double m2r = m_px * m_px - ry * ry;
          // §4.3.6: M summed over the pairs; the smoothing term M_s once (it depends on R only).
          for (std::size_t k = 0; k < np; ++k) {
            const ScaledSource& sk = scaled[si * np + k];
            const double* sat_top = sk.sat.data() + static_cast<std::size_t>(v0 + dy) * w1 + (u0 - rad);
            const double* sat_bot = sk.sat.data() + static_cast<std::size_t>(v0 + dy + p) * w1 + (u0 - rad);
            const float* arow = acc.data() + k * acc_size + static_cast<std::size_t>(dy + rad) * wxp;
            score_row(wx, p, t_sq[k], m2r, 1.0 / (m_px * m_px), k == 0 ? lambda : 0.0, rx2.data(), sat_top,
                      sat_bot, arow, k == 0 ? row.data() : row_k.data());
            if (k > 0)
              for (int x = 0; x < wx; ++x) row[x] += row_k[x];
          }
          count += static_cast<std::uint64_t>(wx) * np;
          for (int k = 0; k < wx; ++k) {
            if (static_cast<int>(heap.size()) == options.keep && !(row[k] <= heap.front().score)) continue;
            const Candidate cand{row[k], static_cast<int>(si), dy, k - rad};
            if (static_cast<int>(heap.size()) < options.keep) {
              heap.push_back(cand);
              std::push_heap(heap.begin(), heap.end());
            } else if (cand < heap.front()) {
              std::pop_heap(heap.begin(), heap.end());
              heap.back() = cand;
              std::push_heap(heap.begin(), heap.end());
            }
          }
        }
      }
      std::sort(heap.begin(), heap.end());
      auto& list = result.lists[static_cast<std::size_t>(f)];
      const double limit = heap.empty() ? 0 : heap.front().score + options.accept_mse * p * p * np;
      for (const Candidate& c : heap) {
        if (c.score > limit) break;
        const ScaledSource& ss = scaled[static_cast<std::size_t>(c.scale_index) * np];
        const double cu = (xc - place.x0_mm) / ss.pitch_mm + ss.pad - 0.5;
        const double cv = (place.y_top_mm - yc) / ss.pitch_mm + ss.pad - 0.5;
        const int u0 = static_cast<int>(std::lround(cu - 0.5 * (p - 1)));
        const int v0 = static_cast<int>(std::lround(cv - 0.5 * (p - 1)));
        Fpt fpt;
        fpt.qx_mm =
            static_cast<float>(place.x0_mm + (u0 + c.dx + 0.5 * (p - 1) - ss.pad + 0.5) * ss.pitch_mm);
        fpt.qy_mm =
            static_cast<float>(place.y_top_mm - (v0 + c.dy + 0.5 * (p - 1) - ss.pad + 0.5) * ss.pitch_mm);
        fpt.scale = static_cast<float>(ss.scale);
        fpt.score = c.score;
        list.push_back(fpt);
      }
      evaluated += count;
      progress.advance();
    }
  };
  run_on_threads(options.threads, worker);
  progress.finish();
  result.scores_evaluated = evaluated.load();
  return result;
}

}  // namespace appfab::lens
