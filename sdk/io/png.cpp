#include "appfab/io/png.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/input_limits.h"

namespace appfab {
namespace {

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

[[noreturn]] void png_error_fn(png_structp png, png_const_charp msg) {
  auto* buf = static_cast<char*>(png_get_error_ptr(png));
  std::snprintf(buf, 256, "%s", msg);
  png_longjmp(png, 1);
}
void png_warning_fn(png_structp, png_const_charp) {}

void check_rows(const std::string& what, int width, int height, int channels) {
  if (width <= 0 || height <= 0)
    throw Error(ErrorCode::kInvalidArgument, "cannot write empty image to " + what);
  if (channels != 1 && channels != 3)
    throw Error(ErrorCode::kInvalidArgument,
                "PNG " + what + ": channels = " + std::to_string(channels) + ", must be 1 or 3");
}

// Header and rows of 8- or 16-bit samples (big-endian as PNG wants) of a gray/RGB image, to
// whatever output `png` has been given (a file or a memory sink).
void emit_rows(png_structp png, png_infop info, int width, int height, int channels, int bits,
               const std::vector<png_byte>& bytes, int zlib_level, double dpi = 0) {
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), bits,
               channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (zlib_level >= 0) {
    png_set_compression_level(png, zlib_level);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  }
  if (dpi > 0) {  // pHYs: pixels per metre (1 inch = 0.0254 m)
    const auto ppm = static_cast<png_uint_32>(std::lround(dpi / 0.0254));
    png_set_pHYs(png, info, ppm, ppm, PNG_RESOLUTION_METER);
  }
  png_write_info(png, info);
  const std::size_t stride = static_cast<std::size_t>(width) * channels * (bits / 8);
  for (int y = 0; y < height; ++y) png_write_row(png, bytes.data() + y * stride);
  png_write_end(png, info);
}

// A libpng writer whose error messages land in `err` (256 bytes); Error(kInternal) when libpng has
// no memory for it.
void create_writer(char* err, png_structp& png, png_infop& info) {
  png = png_create_write_struct(PNG_LIBPNG_VER_STRING, err, png_error_fn, png_warning_fn);
  info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw Error(ErrorCode::kInternal, "libpng: out of memory");
  }
}

// Writes rows of 8- or 16-bit samples for a gray/RGB image to `path`.
void write_rows(const std::string& path, int width, int height, int channels, int bits,
                const std::vector<png_byte>& bytes, int zlib_level = -1, double dpi = 0) {
  check_rows("'" + path + "'", width, height, channels);
  const std::string tmp = temporary_path_for(path);
  FilePtr f(std::fopen(tmp.c_str(), "wb"));
  if (!f) throw Error(ErrorCode::kIo, "cannot write '" + path + "': " + std::strerror(errno));
  char err[256] = {0};
  png_structp png = nullptr;
  png_infop info = nullptr;
  create_writer(err, png, info);
  errno = 0;
  if (setjmp(png_jmpbuf(png))) {
    const int sys = errno;  // libpng says "Write Error"; the failed fwrite's errno says why (ENOSPC)
    png_destroy_write_struct(&png, &info);
    f.reset();
    std::remove(tmp.c_str());
    throw Error(ErrorCode::kIo,
                "cannot write '" + path + "': " + err +
                    (sys != 0 ? std::string(" (") + std::strerror(sys) + ")" : std::string()));
  }
  png_init_io(png, f.get());
  emit_rows(png, info, width, height, channels, bits, bytes, zlib_level, dpi);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(f.get()) != 0) {
    f.reset();
    std::remove(tmp.c_str());
    throw Error(ErrorCode::kIo, "cannot write '" + path + "': " + std::strerror(errno));
  }
  f.reset();
  commit_temporary(tmp, path);
}

void append_to_string(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), length);
}
void flush_nothing(png_structp) {}

// The samples of a float image (clamped to [0, 1], non-finite as 0) as 8- or 16-bit PNG bytes.
std::vector<png_byte> quantise(const ImageF& image, int bits) {
  if (bits != 8 && bits != 16)
    throw Error(ErrorCode::kInvalidArgument, "PNG bits = " + std::to_string(bits) + ": must be 8 or 16");
  const std::size_t n = image.data.size();
  std::vector<png_byte> bytes(n * (bits / 8));
  for (std::size_t i = 0; i < n; ++i) {
    float v = image.data[i];
    v = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
    if (bits == 8) {
      bytes[i] = static_cast<png_byte>(std::lround(v * 255.0f));
    } else {
      const auto s = static_cast<std::uint16_t>(std::lround(v * 65535.0f));
      bytes[2 * i] = static_cast<png_byte>(s >> 8);
      bytes[2 * i + 1] = static_cast<png_byte>(s & 0xff);
    }
  }
  return bytes;
}

}  // namespace

namespace {
// read_png, and the pHYs resolution in dpi when `dpi` is given (0 without one).
ImageF read_png_impl(const std::string& path, double* dpi) {
  check_regular_file(path);  // a FIFO would block fopen, a directory read as "not a PNG"
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) throw Error(ErrorCode::kIo, "cannot open PNG '" + path + "': " + std::strerror(errno));
  png_byte sig[8];
  if (std::fread(sig, 1, 8, f.get()) != 8 || png_sig_cmp(sig, 0, 8) != 0)
    throw Error(ErrorCode::kFormat, "'" + path + "' is not a PNG file");
  char err[256] = {0};
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, err, png_error_fn, png_warning_fn);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error(ErrorCode::kInternal, "libpng: out of memory");
  }
  // Everything with a destructor is constructed before setjmp: a longjmp from libpng must not
  // skip destructors.
  ImageF image;
  std::vector<png_byte> buffer;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error(ErrorCode::kFormat, "corrupt PNG '" + path + "': " + err);
  }
  png_init_io(png, f.get());
  png_set_sig_bytes(png, 8);
  png_read_info(png, info);
  if (dpi) {
    png_uint_32 ppm_x = 0, ppm_y = 0;
    int unit = 0;
    *dpi =
        png_get_pHYs(png, info, &ppm_x, &ppm_y, &unit) && unit == PNG_RESOLUTION_METER ? ppm_x * 0.0254 : 0.0;
  }
  // The IHDR's declared size, checked before a byte of pixels is allocated (a small file can
  // declare 20000 x 20000).
  try {
    check_image_size("PNG '" + path + "'", png_get_image_width(png, info), png_get_image_height(png, info));
  } catch (const Error&) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw;
  }
  const int color = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (color & PNG_COLOR_MASK_ALPHA || png_get_valid(png, info, PNG_INFO_tRNS)) png_set_strip_alpha(png);
  if (depth == 16) png_set_swap(png);  // little-endian 16-bit samples
  png_read_update_info(png, info);
  const int w = static_cast<int>(png_get_image_width(png, info));
  const int h = static_cast<int>(png_get_image_height(png, info));
  const int ch = png_get_channels(png, info);
  const int bits = png_get_bit_depth(png, info);
  const std::size_t stride = png_get_rowbytes(png, info);
  buffer.resize(stride * h);
  rows.resize(h);
  for (int y = 0; y < h; ++y) rows[y] = buffer.data() + y * stride;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  if (ch != 1 && ch != 3)
    throw Error(ErrorCode::kFormat, "PNG '" + path + "': unsupported channel count " + std::to_string(ch));
  image = ImageF(w, h, ch);
  for (int y = 0; y < h; ++y) {
    for (int i = 0; i < w * ch; ++i) {
      float v;
      if (bits == 16) {
        std::uint16_t s;
        std::memcpy(&s, rows[y] + 2 * i, 2);
        v = s / 65535.0f;
      } else {
        v = rows[y][i] / 255.0f;
      }
      image.data[static_cast<std::size_t>(y) * w * ch + i] = v;
    }
  }
  return image;
}

}  // namespace

ImageF read_png(const std::string& path) { return read_png_impl(path, nullptr); }

void write_png(const std::string& path, const ImageF& image, int bits) {
  write_rows(path, image.width, image.height, image.channels, bits, quantise(image, bits));
}

void write_png_dpi(const std::string& path, const ImageF& image, double dpi, int bits) {
  if (!(std::isfinite(dpi) && dpi >= 0 && dpi < 1e6))
    throw Error(ErrorCode::kInvalidArgument,
                "PNG '" + path + "': dpi = " + std::to_string(dpi) + ", must be in [0, 1e6)");
  write_rows(path, image.width, image.height, image.channels, bits, quantise(image, bits), -1, dpi);
}

double read_png_dpi(const std::string& path) {
  double dpi = 0;
  read_png_impl(path, &dpi);
  return dpi;
}

namespace {
std::string encode_rows(int width, int height, int channels, int bits, const std::vector<png_byte>& bytes,
                        int zlib_level) {
  if (zlib_level < -1 || zlib_level > 9)
    throw Error(ErrorCode::kInvalidArgument,
                "PNG zlib_level = " + std::to_string(zlib_level) + ", must be -1..9");
  check_rows("(in memory)", width, height, channels);
  std::string out;
  char err[256] = {0};
  png_structp png = nullptr;
  png_infop info = nullptr;
  create_writer(err, png, info);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error(ErrorCode::kInternal, std::string("libpng: cannot encode the image: ") + err);
  }
  png_set_write_fn(png, &out, append_to_string, flush_nothing);
  emit_rows(png, info, width, height, channels, bits, bytes, zlib_level);
  png_destroy_write_struct(&png, &info);
  return out;
}
}  // namespace

std::string encode_png(const ImageF& image, int bits, int zlib_level) {
  return encode_rows(image.width, image.height, image.channels, bits, quantise(image, bits), zlib_level);
}

std::string encode_png(const Image8& image, int zlib_level) {
  if (image.data.size() != static_cast<std::size_t>(std::max(image.width, 0)) * std::max(image.height, 0) *
                               std::max(image.channels, 0))
    throw Error(ErrorCode::kInvalidArgument, "PNG (in memory): the image holds " +
                                                 std::to_string(image.data.size()) +
                                                 " samples, not width x height x channels");
  return encode_rows(image.width, image.height, image.channels, 8, image.data, zlib_level);
}

void write_png16(const std::string& path, const Image16& image, int zlib_level) {
  std::vector<png_byte> bytes(image.data.size() * 2);
  for (std::size_t i = 0; i < image.data.size(); ++i) {
    bytes[2 * i] = static_cast<png_byte>(image.data[i] >> 8);
    bytes[2 * i + 1] = static_cast<png_byte>(image.data[i] & 0xff);
  }
  if (zlib_level < -1 || zlib_level > 9) {
    throw Error(ErrorCode::kInvalidArgument,
                "PNG '" + path + "': zlib_level = " + std::to_string(zlib_level) + ", must be -1..9");
  }
  write_rows(path, image.width, image.height, image.channels, 16, bytes, zlib_level);
}

float srgb_to_linear(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }
float linear_to_srgb(float v) {
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

ImageF to_gray(const ImageF& image) {
  if (image.channels == 1) return image;
  ImageF g(image.width, image.height, 1);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      g.at(x, y) = 0.2126f * image.at(x, y, 0) + 0.7152f * image.at(x, y, 1) + 0.0722f * image.at(x, y, 2);
  return g;
}

}  // namespace appfab
