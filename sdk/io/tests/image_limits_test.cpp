// Image limits at the decoders (io/input_limits.h): a PNG or EXR that declares more pixels than the
// limits fails with Error(kFormat) naming the file and its declared size before its pixels are
// allocated; directories and devices are refused by name.
#include <ImfChannelList.h>
#include <ImfDoubleAttribute.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <functional>
#include <string>

#include "appfab/core/error.h"
#include "appfab/io/exr.h"
#include "appfab/io/heightmap.h"
#include "appfab/io/png.h"
#include "error_of.h"
#include "temp_dir.h"

namespace appfab {
namespace {

using testing::code_of;
using testing::error_of;
using testing::has;

std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

std::string be32(std::uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}

std::string chunk(const std::string& type, const std::string& data) {
  return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32(type + data));
}

// A valid PNG header declaring width x height 8-bit gray, with a few bytes of pixel data.
std::string png_declaring(std::uint32_t width, std::uint32_t height) {
  const std::string sig = "\x89PNG\r\n\x1a\n";
  const std::string ihdr = be32(width) + be32(height) + std::string("\x08\x00\x00\x00\x00", 5);
  const std::string idat("\x78\x9c\x63\x00\x00\x00\x01\x00\x01", 9);  // zlib of one zero byte
  return sig + chunk("IHDR", ihdr) + chunk("IDAT", idat) + chunk("IEND", "");
}

TEST(ImageSize, PngDeclaring20000SquaredFailsBeforeAllocating) {
  testing::TempDir dir("appfab_png_huge");
  const std::string p = dir / "source.png";
  std::ofstream(p, std::ios::binary) << png_declaring(20000, 20000);
  const std::string msg = error_of([&] { read_png(p); });
  EXPECT_TRUE(has(msg, "PNG '" + p + "': 20000 x 20000 pixels exceeds the limit")) << msg;
  EXPECT_EQ(code_of([&] { read_png(p); }), ErrorCode::kFormat);
}

TEST(ImageSize, PngDirectoryAndDeviceAreNamed) {
  testing::TempDir dir("appfab_png_dir");
  EXPECT_TRUE(has(error_of([&] { read_png(dir.str()); }), "is a directory"));
  EXPECT_TRUE(has(error_of([] { read_png("/dev/zero"); }), "not a regular file"));
}

// An EXR whose header declares width x height (the pixels are never written).
void write_exr_header(const std::string& path, int width, int height) {
  Imf::Header h(width, height);
  h.channels().insert("Z", Imf::Channel(Imf::FLOAT));
  h.insert("appfab.pixel_mm", Imf::DoubleAttribute(0.05));
  h.insert("appfab.origin_x_mm", Imf::DoubleAttribute(0));
  h.insert("appfab.origin_y_mm", Imf::DoubleAttribute(0));
  Imf::OutputFile f(path.c_str(), h);
}

TEST(ImageSize, ExrAndHeightMapOf20000SquaredFailBeforeAllocating) {
  testing::TempDir dir("appfab_exr_huge");
  const std::string p = dir / "heightmap.exr";
  write_exr_header(p, 20000, 20000);
  for (const auto& read :
       {std::function<void()>([&] { read_exr(p); }), std::function<void()>([&] { read_heightmap(p); })}) {
    const std::string msg = error_of(read);
    EXPECT_TRUE(has(msg, "EXR '" + p + "': 20000 x 20000 pixels exceeds the limit")) << msg;
    EXPECT_EQ(code_of(read), ErrorCode::kFormat);
  }
}

TEST(ImageSize, ExrDirectoryAndDeviceAreNamed) {
  testing::TempDir dir("appfab_exr_dir");
  EXPECT_TRUE(has(error_of([&] { read_exr(dir.str()); }), "is a directory"));
  EXPECT_TRUE(has(error_of([] { read_exr("/dev/zero"); }), "not a regular file"));
}

}  // namespace
}  // namespace appfab
