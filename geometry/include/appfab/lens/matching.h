// Facet–patch matching (spec §4.3.2, eq. 4.1): ranked facet–patch transformations (FPTs).
//
// Contract
//   The target (gray, values in [0, 1]) is resampled to N·p × N·p pixels, p = tile_px, and cut into
//   N × N tiles, tile (i, j) ↔ facet (i, j) of setup.h. For each scale s the source is resampled
//   (area filter) to the pitch facet_mm·s/p, so one tile pixel meets one source sample; each tile is
//   compared with every patch offset (R_x, R_y) within ±search_fraction/2 of the source width from
//   the patch directly below the facet:
//     M = M_d + λ·w·M_s,  M_d = Σ_P (T − S)²  (eq. 4.1),
//     M_s = (m² − R_x² − R_y²)⁻¹ − m⁻²,  R and m (the search window) in source pixels,
//     λ = |P|² (the spec's 255²·P² with intensities in [0, 1] instead of 0..255; |P| = p² pixels),
//   w = smoothing_weight (1 = the spec). Patches reaching outside the source see black (0), as the
//   simulator does. Per facet the best `keep` FPTs with M ≤ M_best + accept_mse·|P| are kept, sorted
//   by M (ties by scale index, then offset), so results depend only on the inputs, never on threads.
//   The offset is stored as the patch centre on the source plane (q_x, q_y in mm).
//   Cost: N²·(scales)·(window/pitch)²·p² multiply-adds: the kernel is vectorised along R_x
//   (AVX2 clone when the CPU has it) and facets are spread over `threads` threads (0: all cores).
//   Errors: Error(kInvalidArgument) for empty images, bad options, or a target smaller than N.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "appfab/io/image.h"
#include "appfab/lens/setup.h"

namespace appfab::lens {

struct Fpt {
  float qx_mm = 0, qy_mm = 0;  // patch centre on the source plane
  float scale = 1;             // patch size / facet size
  float score = 0;             // M of eq. 4.1 (+ smoothing)
};

struct MatchingOptions {
  int tile_px = 0;  // p; 0: target width / N, capped at 16
  std::vector<double> scales = {0.5, 0.75, 1.0, 1.5};
  double smoothing_weight = 1.0;  // w in M = M_d + λ·w·M_s
  int keep = 24;                  // FPTs kept per facet
  double accept_mse = 0.01;       // acceptance threshold above the best, per pixel
  int threads = 0;                // 0: std::thread::hardware_concurrency()
  // Centre of each facet's search window relative to the facet centre (mm): where an eye off the
  // lens axis looks through a flat lens (variants.h); 0 for the eye above the lens centre.
  double window_dx_mm = 0, window_dy_mm = 0;
  void validate() const;
};

struct MatchResult {
  int facets = 0;                       // N
  int tile_px = 0;                      // p actually used
  ImageF target;                        // the resampled target, N·p square (= targets[0])
  std::vector<ImageF> targets;          // every pair's resampled target (match_pairs)
  std::vector<std::vector<Fpt>> lists;  // N² lists, facet (i, j) at j·N + i, best first
  std::uint64_t scores_evaluated = 0;
};

MatchResult match_facets(const LensSetup& setup, const ImageF& source, const ImageF& target,
                         const MatchingOptions& options);

// Several source → target pairs seen through the same facets at the same patch position (§4.3.6:
// multiple pairings, rotations — the rotated source is one more pair —, colour channels): M is
// summed over the pairs (M_d of every pair, M_s once), the acceptance threshold scales with the
// pair count. All sources must have one size, all targets one size (Error(kInvalidArgument) naming
// the pair). One pair is match_facets exactly.
struct MatchPair {
  const ImageF* source = nullptr;
  const ImageF* target = nullptr;
};
MatchResult match_pairs(const LensSetup& setup, const std::vector<MatchPair>& pairs,
                        const MatchingOptions& options);

// Error(kInvalidArgument) "<what> <k>: WxH differs from <what> 0 (WxH): every <what> of one lens
// must have the same size" unless `image` is as large as `first`.
void require_same_size(const std::string& what, std::size_t k, const ImageF& image, const ImageF& first);

// Area-filtered resampling of a gray image: output pixel (c, r) averages the input over the
// pitch_x × pitch_y (input pixels) rectangle centred at input coords (x0 + (c+0.5)·pitch_x,
// y0 + (r+0.5)·pitch_y), input pixel k spanning [k, k+1) (bilinear sub-samples, ⌈pitch⌉² of them);
// outside the input reads as `outside`.
ImageF resample_area(const ImageF& in, double x0_px, double y0_px, double pitch_x_px, double pitch_y_px,
                     int width, int height, float outside = 0.0f);

}  // namespace appfab::lens
