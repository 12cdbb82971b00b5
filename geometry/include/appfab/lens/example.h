// Procedural example images for lens design (no network, no external data).
//
// Contract
//   random_circles: a gray image of `count` random discs (radius 1–4 % of the width, gray levels
//   uniform in [0, 1]) drawn over mid gray, anti-aliased, deterministic for the seed — the source of
//   Fig. 4.11's example. picture: a procedural gray "panda" face (ellipses), the target of the example
//   pair. Both size × size; Error(kInvalidArgument) for size < 8 or above kMaxExampleSizePx, and for a
//   circle count outside [0, 4 kMaxExampleSizePx].
#pragma once

#include <cstdint>

#include "appfab/io/image.h"

namespace appfab::lens {

// The largest example image, pixels per side: 8192² floats are 256 MB; larger ones only exhaust memory.
inline constexpr int kMaxExampleSizePx = 8192;

ImageF random_circles(int size, int count, std::uint64_t seed);
ImageF picture(int size);

}  // namespace appfab::lens
