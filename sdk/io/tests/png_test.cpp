#include "appfab/io/png.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "appfab/core/error.h"

namespace appfab {
namespace {

std::string temp_name(const char* stem) {
  return (std::filesystem::temp_directory_path() / (std::string(stem) + std::to_string(::getpid()) + ".png"))
      .string();
}

TEST(Png, RoundTrip16BitGrayIsExactToOneStep) {
  ImageF img(37, 21, 1);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) img.at(x, y) = (x * 21 + y) / float(37 * 21);
  const std::string path = temp_name("appfab_png16_");
  write_png(path, img, 16);
  const ImageF back = read_png(path);
  ASSERT_EQ(back.width, 37);
  ASSERT_EQ(back.height, 21);
  ASSERT_EQ(back.channels, 1);
  for (std::size_t i = 0; i < img.data.size(); ++i)
    EXPECT_NEAR(back.data[i], img.data[i], 0.5 / 65535.0 + 1e-7);
  std::remove(path.c_str());
}

TEST(Png, RoundTrip8BitRgbAndClamps) {
  ImageF img(4, 3, 3);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = (i % 5) / 4.0f;
  img.data[0] = 2.0f;   // clamped to 1
  img.data[1] = -1.0f;  // clamped to 0
  const std::string path = temp_name("appfab_png8_");
  write_png(path, img, 8);
  const ImageF back = read_png(path);
  ASSERT_EQ(back.channels, 3);
  EXPECT_FLOAT_EQ(back.data[0], 1.0f);
  EXPECT_FLOAT_EQ(back.data[1], 0.0f);
  for (std::size_t i = 2; i < img.data.size(); ++i)
    EXPECT_NEAR(back.data[i], img.data[i], 0.5 / 255.0 + 1e-6);
  std::remove(path.c_str());
}

TEST(Png, EncodedInMemoryIsTheFileWritePngWrites) {
  ImageF img(19, 7, 3);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = (i % 11) / 10.0f;
  const std::string path = temp_name("appfab_png_mem_");
  write_png(path, img);
  std::ifstream in(path, std::ios::binary);
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(encode_png(img), file);
  std::remove(path.c_str());
  EXPECT_THROW(encode_png(ImageF{}), Error);
  EXPECT_THROW(encode_png(img, 12), Error);
  EXPECT_THROW(encode_png(img, 8, 10), Error);
  // A fast, unfiltered encoding decodes to the same samples.
  const std::string fast = encode_png(img, 8, 1);
  EXPECT_EQ(fast.substr(1, 3), "PNG");
  const std::string fast_path = temp_name("appfab_png_mem_fast_");
  {
    std::ofstream out(fast_path, std::ios::binary);
    out << fast;
  }
  const ImageF back = read_png(fast_path);
  ASSERT_EQ(back.data.size(), img.data.size());
  for (std::size_t i = 0; i < img.data.size(); ++i)
    EXPECT_NEAR(back.data[i], img.data[i], 0.5 / 255.0 + 1e-7);
  std::remove(fast_path.c_str());
  // 8-bit pixels are written unchanged: the same file as their float copy.
  Image8 bytes(19, 7, 3);
  ImageF as_float(19, 7, 3);
  for (std::size_t i = 0; i < bytes.data.size(); ++i) {
    bytes.data[i] = static_cast<std::uint8_t>((i * 37) % 256);
    as_float.data[i] = bytes.data[i] / 255.0f;
  }
  EXPECT_EQ(encode_png(bytes), encode_png(as_float));
  bytes.data.pop_back();
  EXPECT_THROW(encode_png(bytes), Error);
}

TEST(Png, RejectsNonPngAndTruncatedFiles) {
  const std::string path = temp_name("appfab_notpng_");
  { std::ofstream(path) << "this is not a png"; }
  EXPECT_THROW(read_png(path), Error);
  // A valid PNG cut in half is a format error, not a crash.
  ImageF img(64, 64, 1, 0.5f);
  write_png(path, img, 8);
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size / 2);
  try {
    read_png(path);
    FAIL() << "truncated PNG was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFormat);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::remove(path.c_str());
  EXPECT_THROW(read_png("/nonexistent/dir/x.png"), Error);
}

TEST(Png, SrgbTransferIsInverse) {
  for (float v : {0.0f, 0.001f, 0.04f, 0.2f, 0.5f, 1.0f})
    EXPECT_NEAR(linear_to_srgb(srgb_to_linear(v)), v, 1e-6);
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.21404f, 1e-4);  // standard sRGB value
}

}  // namespace
}  // namespace appfab

namespace appfab {
namespace {

// The print resolution travels in the pHYs chunk as pixels per metre (a universal lens's sources).
TEST(Png, PrintResolutionIsWrittenInPhys) {
  ImageF img(8, 4, 1);
  for (std::size_t k = 0; k < img.data.size(); ++k) img.data[k] = static_cast<float>(k % 5 * 51) / 255.0f;
  const std::string path = temp_name("appfab_pngdpi_");
  write_png_dpi(path, img, 300.0);
  EXPECT_NEAR(read_png_dpi(path), 300.0, 0.0127);  // 11811 px/m
  EXPECT_EQ(read_png(path).data, img.data);
  write_png(path, img);
  EXPECT_EQ(read_png_dpi(path), 0.0);  // no pHYs
  EXPECT_THROW(write_png_dpi(path, img, -1.0), Error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace appfab
