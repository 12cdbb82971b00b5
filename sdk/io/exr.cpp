#include "appfab/io/exr.h"

#include <ImfChannelList.h>
#include <ImfDoubleAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>

#include <cstdio>
#include <filesystem>
#include <set>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/input_limits.h"

namespace appfab {

const ExrChannel& ExrImage::channel(const std::string& name) const {
  for (const auto& c : channels)
    if (c.name == name) return c;
  std::string present;
  for (const auto& c : channels) present += (present.empty() ? "" : ", ") + c.name;
  throw Error(ErrorCode::kNotFound, "EXR channel '" + name + "' not found (channels: " + present + ")");
}

ExrChannel& ExrImage::add_channel(const std::string& name) {
  channels.push_back({name, std::vector<float>(static_cast<std::size_t>(width) * height, 0.0f)});
  return channels.back();
}

double ExrImage::attribute_double(const std::string& name) const {
  auto it = attributes.find(name);
  if (it == attributes.end()) throw Error(ErrorCode::kNotFound, "EXR attribute '" + name + "' missing");
  if (auto* d = std::get_if<double>(&it->second)) return *d;
  if (auto* i = std::get_if<int>(&it->second)) return *i;
  throw Error(ErrorCode::kFormat, "EXR attribute '" + name + "' is not a number");
}

std::string ExrImage::attribute_string(const std::string& name) const {
  auto it = attributes.find(name);
  if (it == attributes.end()) throw Error(ErrorCode::kNotFound, "EXR attribute '" + name + "' missing");
  if (auto* s = std::get_if<std::string>(&it->second)) return *s;
  throw Error(ErrorCode::kFormat, "EXR attribute '" + name + "' is not a string");
}

void write_exr(const std::string& path, const ExrImage& image) {
  if (image.width <= 0 || image.height <= 0 || image.channels.empty())
    throw Error(ErrorCode::kInvalidArgument, "cannot write empty EXR image to '" + path + "'");
  const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
  std::set<std::string> names;
  for (const auto& c : image.channels) {
    if (c.name.empty() || !names.insert(c.name).second)
      throw Error(ErrorCode::kInvalidArgument,
                  "EXR '" + path + "': empty or duplicate channel name '" + c.name + "'");
    if (c.data.size() != n)
      throw Error(ErrorCode::kInvalidArgument, "EXR '" + path + "': channel '" + c.name + "' has " +
                                                   std::to_string(c.data.size()) + " values, expected " +
                                                   std::to_string(n));
  }
  const std::string tmp = temporary_path_for(path);
  try {
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const auto& [key, value] : image.attributes) {
      if (auto* i = std::get_if<int>(&value))
        header.insert(key, Imf::IntAttribute(*i));
      else if (auto* d = std::get_if<double>(&value))
        header.insert(key, Imf::DoubleAttribute(*d));
      else
        header.insert(key, Imf::StringAttribute(std::get<std::string>(value)));
    }
    Imf::FrameBuffer fb;
    for (const auto& c : image.channels) {
      header.channels().insert(c.name, Imf::Channel(Imf::FLOAT));
      fb.insert(c.name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(c.data.data())),
                                   sizeof(float), sizeof(float) * image.width));
    }
    {
      Imf::OutputFile file(tmp.c_str(), header);
      file.setFrameBuffer(fb);
      file.writePixels(image.height);
    }
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw Error(ErrorCode::kIo, "cannot write EXR '" + path + "': " + e.what());
  }
  commit_temporary(tmp, path);
}

ExrImage read_exr(const std::string& path) {
  check_regular_file(path);  // a FIFO would block the decoder, a directory confuse it
  ExrImage image;
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    // The data window's size, checked (in 64 bits: the corners are any ints) before allocating.
    const std::int64_t w = std::int64_t{dw.max.x} - dw.min.x + 1, h = std::int64_t{dw.max.y} - dw.min.y + 1;
    check_image_size("EXR '" + path + "'", w, h);
    image.width = static_cast<int>(w);
    image.height = static_cast<int>(h);
    std::int64_t channels = 0;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) ++channels;
    if (channels * w * h > kMaxImageSamples)
      throw Error(ErrorCode::kFormat, "EXR '" + path + "': " + std::to_string(channels) + " channels of " +
                                          std::to_string(w) + " x " + std::to_string(h) +
                                          " pixels exceed the limit of " + std::to_string(kMaxImageSamples) +
                                          " samples");
    for (auto it = header.begin(); it != header.end(); ++it) {
      const std::string name = it.name();
      if (auto* i = dynamic_cast<const Imf::IntAttribute*>(&it.attribute()))
        image.attributes[name] = i->value();
      else if (auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&it.attribute()))
        image.attributes[name] = d->value();
      else if (auto* f = dynamic_cast<const Imf::FloatAttribute*>(&it.attribute()))
        image.attributes[name] = static_cast<double>(f->value());
      else if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        image.attributes[name] = s->value();
    }
    Imf::FrameBuffer fb;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
      auto& c = image.add_channel(it.name());
      // The data window may not start at 0: offset the base pointer as OpenEXR expects.
      char* base =
          reinterpret_cast<char*>(c.data.data()) -
          (static_cast<std::ptrdiff_t>(dw.min.x) + static_cast<std::ptrdiff_t>(dw.min.y) * image.width) *
              static_cast<std::ptrdiff_t>(sizeof(float));
      fb.insert(it.name(), Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * image.width));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(ErrorCode::kFormat, "cannot read EXR '" + path + "' (truncated or corrupt?): " + e.what());
  }
  return image;
}

}  // namespace appfab
