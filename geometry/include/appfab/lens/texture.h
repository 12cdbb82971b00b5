// Texture synthesis for the camouflage of universal-lens sources (spec §4.4.2).
//
// Contract
//   synthesize_texture fills the pixels of `image` (gray) marked in `fill` from an exemplar, by
//   non-parametric sampling (Efros & Leung 1999, "Texture synthesis by non-parametric sampling",
//   ICCV): pixels are synthesised in onion-peel order (breadth-first layers outwards from the
//   known pixels: those not in `fill`); each takes the exemplar pixel whose window_px × window_px
//   neighbourhood best matches its own known and already synthesised neighbours (SSD weighted by
//   a Gaussian of σ = window/6.4, as Efros & Leung), choosing at random (seeded) among the
//   candidates within (1 + 0.1) of the best. The candidates are Ashikhmin's coherent set
//   (Ashikhmin 2001, "Synthesizing natural textures", I3D): for each synthesised or exemplar-drawn
//   neighbour, the exemplar position that continues it, plus `random_candidates` uniform positions
//   (seeded), so the cost is linear in the filled pixels; `exhaustive` searches every window instead.
//   Exemplar positions are the centres whose whole window lies on valid exemplar pixels (exemplar_valid:
//   empty = all). Known pixels of `image` that are exemplar pixels too (exemplar_is_image) continue from
//   their own position. Deterministic for the seed; single thread. Errors: Error(kInvalidArgument) for
//   mismatched sizes, an even or < 3 window, or an exemplar with no valid window.
#pragma once

#include <cstdint>
#include <vector>

#include "appfab/io/image.h"

namespace appfab::lens {

struct TextureOptions {
  int window_px = 7;
  int random_candidates = 32;
  bool exhaustive = false;  // every valid exemplar window is a candidate (Efros & Leung exactly; slow)
  std::uint64_t seed = 1;
  void validate() const;
};

// fill: one byte per pixel, 0 known, 1 to fill, 2 ignored (neither compared nor filled);
// exemplar_valid: one byte per exemplar pixel (nonzero = usable). When exemplar_is_image, `exemplar` must
// be `image` itself (same size) and its valid pixels are the known ones.
void synthesize_texture(ImageF* image, const std::vector<std::uint8_t>& fill, const ImageF& exemplar,
                        const std::vector<std::uint8_t>& exemplar_valid, bool exemplar_is_image,
                        const TextureOptions& options);

}  // namespace appfab::lens
