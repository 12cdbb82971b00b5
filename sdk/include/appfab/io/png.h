// PNG reading and writing (libpng).
//
// Contract
//   read_png: 8- or 16-bit gray, gray+alpha, RGB or RGBA files; palette files are expanded; alpha
//   is dropped. Values are returned as floats in [0, 1], in the file's own encoding (sRGB files
//   stay gamma-encoded: call srgb_to_linear when linear values are needed). `channels` is 1 or 3.
//   write_png: 1 or 3 channels, values clamped to [0, 1], 8 or 16 bits per sample. The file is
//   written to "<path>.tmp" and renamed, so a crash never leaves a half-written PNG at `path`.
//   encode_png: the same PNG as write_png (zlib_level as write_png16's) in memory, for a server
//   that sends images rather than writing them (the editor's previews); Error(kInvalidArgument)
//   for an empty image, a bad channel count, bits or zlib_level. The Image8 overload writes the
//   samples unchanged (already sRGB-encoded pixels).
//   Errors: Error(kIo) when the file cannot be opened or written, Error(kFormat) when it is not a
//   valid PNG, Error(kInvalidArgument) for an empty image or a bad channel count.
#pragma once

#include <string>

#include "appfab/io/image.h"

namespace appfab {

ImageF read_png(const std::string& path);
void write_png(const std::string& path, const ImageF& image, int bits = 8);
std::string encode_png(const ImageF& image, int bits = 8, int zlib_level = -1);
std::string encode_png(const Image8& image, int zlib_level = -1);  // 8-bit samples as they are
// write_png with the print resolution in the pHYs chunk (dpi > 0; stored as pixels per metre,
// rounded, so read_png_dpi returns it within 0.0127 dpi); dpi = 0 writes no pHYs.
// read_png_dpi: the pHYs resolution in dpi, 0 when the file has none (or no metre unit).
void write_png_dpi(const std::string& path, const ImageF& image, double dpi, int bits = 8);
double read_png_dpi(const std::string& path);
// Direct 16-bit write of integer samples (height maps, raw frames). zlib_level -1 is libpng's
// default; 0..9 sets the zlib level and turns row filtering off (1: fast, for camera frames that
// are written as they arrive).
void write_png16(const std::string& path, const Image16& image, int zlib_level = -1);

float srgb_to_linear(float v);
float linear_to_srgb(float v);

// Collapse RGB to luminance (Rec. 709 weights on the stored values); gray passes through.
ImageF to_gray(const ImageF& image);

}  // namespace appfab
