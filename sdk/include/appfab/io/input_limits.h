// Input limits: the largest inputs the readers accept, so a hostile or mistaken file fails with a
// clear Error naming the file and the limit instead of exhausting memory or the stack.
//
// Contract
//   Every file reader goes through read_file (atomic_file.h) or, for JSON, read_json_file
//   (json_file.h); the image decoders check the declared dimensions (PNG IHDR, EXR data window) and
//   the JSON readers the sizes they declare (device geometry sensor) against these limits before
//   allocating. The reasons are given in docs/conventions.md ("Input limits").
//   check_image_size(what, width, height) throws Error(kFormat) "<what>: W x H pixels exceeds ..."
//   unless 1 <= width, height <= kMaxImageSidePx and width·height <= kMaxImagePixels; `what` names
//   the file (and field) the size comes from.
//   format_bytes(n): "4.0 GiB", "389 KiB", "12 bytes" for messages.
#pragma once

#include <cstdint>
#include <string>

namespace appfab {

// Any file read whole (toolpaths, STL meshes, session events, frames hashed for resume): 1 GiB.
inline constexpr std::uint64_t kMaxFileBytes = std::uint64_t{1} << 30;
// A JSON document (measurement, database, calibration, program, pigments, recipe, lens.json, ...):
// 128 MiB of text (two bands of 10^6 profile samples); the DOM takes several times that in memory.
inline constexpr std::uint64_t kMaxJsonFileBytes = std::uint64_t{128} << 20;
// Nesting depth of a JSON document (arrays and objects); appfab's own files nest at most 6 deep.
inline constexpr int kMaxJsonDepth = 64;
// Images (PNG, EXR, height maps) and sensor sizes: each side and the pixel count (8192² = 2^26:
// 256 MiB per float channel).
inline constexpr std::int64_t kMaxImageSidePx = 32768;
inline constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 26;
// All channels of one EXR together (a measurement's EXR holds two planes per band): 2^28 floats, 1 GiB.
inline constexpr std::int64_t kMaxImageSamples = std::int64_t{1} << 28;

void check_image_size(const std::string& what, std::int64_t width, std::int64_t height);
std::string format_bytes(std::uint64_t n);

}  // namespace appfab
