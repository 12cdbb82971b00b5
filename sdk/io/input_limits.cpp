#include "appfab/io/input_limits.h"

#include <cstdio>

#include "appfab/core/error.h"

namespace appfab {

std::string format_bytes(std::uint64_t n) {
  char buf[64];
  if (n < 1024) {
    std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(n));
  } else if (n < (std::uint64_t{1} << 20)) {
    std::snprintf(buf, sizeof buf, "%.0f KiB", static_cast<double>(n) / 1024.0);
  } else if (n < (std::uint64_t{1} << 30)) {
    std::snprintf(buf, sizeof buf, "%.1f MiB", static_cast<double>(n) / (1024.0 * 1024.0));
  } else {
    std::snprintf(buf, sizeof buf, "%.1f GiB", static_cast<double>(n) / (1024.0 * 1024.0 * 1024.0));
  }
  return buf;
}

void check_image_size(const std::string& what, std::int64_t width, std::int64_t height) {
  const std::string size = std::to_string(width) + " x " + std::to_string(height) + " pixels";
  if (width < 1 || height < 1) throw Error(ErrorCode::kFormat, what + ": " + size + ": the image is empty");
  if (width > kMaxImageSidePx || height > kMaxImageSidePx)
    throw Error(ErrorCode::kFormat, what + ": " + size + ": a side exceeds the limit of " +
                                        std::to_string(kMaxImageSidePx) + " pixels");
  if (width * height > kMaxImagePixels)
    throw Error(ErrorCode::kFormat, what + ": " + size + " exceeds the limit of " +
                                        std::to_string(kMaxImagePixels) + " pixels (8192 x 8192)");
}

}  // namespace appfab
