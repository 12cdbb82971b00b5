#include "appfab/camera/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "appfab/core/error.h"

namespace appfab::camera {

std::uint32_t fourcc_of(V4l2Format f) {
  switch (f) {
    case V4l2Format::kGrey: return V4L2_PIX_FMT_GREY;
    case V4l2Format::kY10: return V4L2_PIX_FMT_Y10;
    case V4l2Format::kY12: return V4L2_PIX_FMT_Y12;
    case V4l2Format::kY16: return V4L2_PIX_FMT_Y16;
  }
  return V4L2_PIX_FMT_Y16;
}

V4l2Format v4l2_format_from_fourcc(std::uint32_t fourcc) {
  for (V4l2Format f : {V4l2Format::kGrey, V4l2Format::kY10, V4l2Format::kY12, V4l2Format::kY16}) {
    if (fourcc_of(f) == fourcc) return f;
  }
  char s[5] = {static_cast<char>(fourcc & 0xff), static_cast<char>((fourcc >> 8) & 0xff),
               static_cast<char>((fourcc >> 16) & 0xff), static_cast<char>((fourcc >> 24) & 0xff), 0};
  throw Error(ErrorCode::kUnsupported, std::string("V4L2 pixel format '") + s +
                                           "' is not a supported mono format (GREY, Y10, Y12, Y16)");
}

const char* v4l2_format_name(V4l2Format f) {
  switch (f) {
    case V4l2Format::kGrey: return "GREY";
    case V4l2Format::kY10: return "Y10";
    case V4l2Format::kY12: return "Y12";
    case V4l2Format::kY16: return "Y16";
  }
  return "Y16";
}

V4l2Format v4l2_format_from_name(const std::string& name) {
  for (V4l2Format f : {V4l2Format::kGrey, V4l2Format::kY10, V4l2Format::kY12, V4l2Format::kY16}) {
    if (name == v4l2_format_name(f)) return f;
  }
  throw Error(ErrorCode::kInvalidArgument, "V4L2 format '" + name + "': expected GREY, Y10, Y12 or Y16");
}

int v4l2_bytes_per_pixel(V4l2Format f) { return f == V4l2Format::kGrey ? 1 : 2; }

Image16 unpack_v4l2_mono(const std::uint8_t* data, std::size_t bytes, V4l2Format format, int width,
                         int height, int bytes_per_line, int bit_depth) {
  require(width > 0 && height > 0, "unpack_v4l2_mono: empty image");
  require(bit_depth >= 8 && bit_depth <= 16, "bit_depth", bit_depth, "must be 8..16");
  const int bpp = v4l2_bytes_per_pixel(format);
  if (bytes_per_line < width * bpp) {
    throw Error(ErrorCode::kFormat, "V4L2 " + std::string(v4l2_format_name(format)) +
                                        " buffer: bytesperline " + std::to_string(bytes_per_line) +
                                        " < width × " + std::to_string(bpp));
  }
  const std::size_t need =
      static_cast<std::size_t>(bytes_per_line) * (height - 1) + static_cast<std::size_t>(width) * bpp;
  if (bytes < need) {
    throw Error(ErrorCode::kFormat, "V4L2 " + std::string(v4l2_format_name(format)) + " buffer of " +
                                        std::to_string(bytes) + " bytes is short: " + std::to_string(width) +
                                        "x" + std::to_string(height) + " needs " + std::to_string(need));
  }
  const int max_dn = (1 << bit_depth) - 1;
  Image16 img(width, height, 1);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = data + static_cast<std::size_t>(y) * bytes_per_line;
    std::uint16_t* out = &img.at(0, y);
    for (int x = 0; x < width; ++x) {
      const int v = bpp == 1 ? row[x] : (row[2 * x] | (row[2 * x + 1] << 8));  // little-endian words
      if (v > max_dn) {
        throw Error(ErrorCode::kFormat, "V4L2 " + std::string(v4l2_format_name(format)) + " pixel (" +
                                            std::to_string(x) + ", " + std::to_string(y) +
                                            ") = " + std::to_string(v) + " exceeds " +
                                            std::to_string(bit_depth) + " bits");
      }
      out[x] = static_cast<std::uint16_t>(v);
    }
  }
  return img;
}

std::int64_t quantise_control(double value, const ControlRange& r) {
  require(r.maximum >= r.minimum && r.step > 0, "V4L2 control range: maximum < minimum or step <= 0");
  require(std::isfinite(value), "V4L2 control value", value, "must be finite");
  const double k = std::round((value - static_cast<double>(r.minimum)) / static_cast<double>(r.step));
  const std::int64_t kmax = (r.maximum - r.minimum) / r.step;
  const std::int64_t kk = std::clamp(static_cast<std::int64_t>(std::max(k, 0.0)), std::int64_t{0}, kmax);
  return r.minimum + kk * r.step;
}

V4l2Uri parse_v4l2_uri(const std::string& uri) {
  const std::string prefix = "v4l2:";
  if (uri.rfind(prefix, 0) != 0 || uri.size() == prefix.size()) {
    throw Error(ErrorCode::kInvalidArgument,
                "camera URI '" + uri + "': expected v4l2:/dev/videoN or v4l2:name=TEXT");
  }
  V4l2Uri u;
  std::string rest = uri.substr(prefix.size());
  const auto comma = rest.find(",format=");
  if (comma != std::string::npos) {
    u.format = v4l2_format_from_name(rest.substr(comma + 8));
    rest = rest.substr(0, comma);
  }
  if (rest.rfind("name=", 0) == 0) {
    u.name = rest.substr(5);
    if (u.name.empty()) throw Error(ErrorCode::kInvalidArgument, "camera URI '" + uri + "': empty name");
  } else if (rest.rfind("/", 0) == 0) {
    u.path = rest;
  } else {
    throw Error(ErrorCode::kInvalidArgument,
                "camera URI '" + uri + "': expected v4l2:/dev/videoN or v4l2:name=TEXT");
  }
  return u;
}

namespace {
void require_settle_frames(int n, const char* what) { require(n >= 1 && n <= 8, what, n, "must be 1..8"); }
// The options checked before any member is built from them (the filter would name itself otherwise).
const V4l2Options& validated(const V4l2Options& o) {
  o.validate();
  return o;
}
}  // namespace

void V4l2Options::validate() const {
  require(buffers >= 2 && buffers <= 32, "V4l2Options.buffers", buffers, "must be 2..32");
  require(y16_bits >= 8 && y16_bits <= 16, "V4l2Options.y16_bits", y16_bits, "must be 8..16");
  require_settle_frames(settle_frames, "V4l2Options.settle_frames");
}

StaleFrameFilter::StaleFrameFilter(int settle_frames) : settle_frames_(settle_frames) {
  require_settle_frames(settle_frames, "StaleFrameFilter settle_frames");
}

void StaleFrameFilter::trigger(bool streaming) { skip_ = streaming ? settle_frames_ : 0; }

bool StaleFrameFilter::accept() {
  if (skip_ == 0) return true;
  --skip_;
  return false;
}

namespace {

int open_capture_node(const std::string& path, v4l2_capability* cap) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw Error(ErrorCode::kIo, "cannot open camera '" + path + "': " + std::strerror(errno));
  std::memset(cap, 0, sizeof *cap);
  if (::ioctl(fd, VIDIOC_QUERYCAP, cap) < 0) {
    const int err = errno;
    ::close(fd);
    throw Error(ErrorCode::kUnsupported,
                "'" + path + "' is not a V4L2 device (VIDIOC_QUERYCAP: " + std::strerror(err) + ")");
  }
  const std::uint32_t caps =
      (cap->capabilities & V4L2_CAP_DEVICE_CAPS) ? cap->device_caps : cap->capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    ::close(fd);
    throw Error(ErrorCode::kUnsupported, "'" + path + "' is not a V4L2 streaming capture device");
  }
  return fd;
}

}  // namespace

V4l2Camera::V4l2Camera(const std::string& uri, const V4l2Options& options)
    : options_(validated(options)), filter_(options_.settle_frames) {
  const V4l2Uri u = parse_v4l2_uri(uri);
  v4l2_capability cap{};
  if (!u.path.empty()) {
    path_ = u.path;
    fd_ = open_capture_node(path_, &cap);
  } else {
    for (int i = 0; i < 64 && fd_ < 0; ++i) {
      const std::string p = "/dev/video" + std::to_string(i);
      if (!std::filesystem::exists(p)) continue;
      try {
        const int fd = open_capture_node(p, &cap);
        if (std::string(reinterpret_cast<const char*>(cap.card)).find(u.name) != std::string::npos) {
          fd_ = fd;
          path_ = p;
        } else {
          ::close(fd);
        }
      } catch (const Error&) {
        continue;  // not a capture node
      }
    }
    if (fd_ < 0)
      throw Error(ErrorCode::kNotFound, "no V4L2 capture device whose name contains '" + u.name + "'");
  }
  card_ = reinterpret_cast<const char*>(cap.card);
  driver_ = reinterpret_cast<const char*>(cap.driver);
  bus_ = reinterpret_cast<const char*>(cap.bus_info);
  // Pixel format: the requested one, or the deepest mono format the driver accepts.
  std::vector<V4l2Format> tries = u.format ? std::vector<V4l2Format>{*u.format}
                                           : std::vector<V4l2Format>{V4l2Format::kY16, V4l2Format::kY12,
                                                                     V4l2Format::kY10, V4l2Format::kGrey};
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  xioctl(VIDIOC_G_FMT, &fmt, "VIDIOC_G_FMT");
  bool ok = false;
  for (V4l2Format f : tries) {
    v4l2_format want = fmt;
    want.fmt.pix.pixelformat = fourcc_of(f);
    want.fmt.pix.field = V4L2_FIELD_NONE;
    if (::ioctl(fd_, VIDIOC_S_FMT, &want) == 0 && want.fmt.pix.pixelformat == fourcc_of(f)) {
      fmt = want;
      format_ = f;
      ok = true;
      break;
    }
  }
  if (!ok) {
    ::close(fd_);
    fd_ = -1;
    throw Error(ErrorCode::kUnsupported,
                "camera '" + path_ + "' (" + card_ + ") accepts none of the mono formats asked for");
  }
  width_ = static_cast<int>(fmt.fmt.pix.width);
  height_ = static_cast<int>(fmt.fmt.pix.height);
  bytes_per_line_ = static_cast<int>(fmt.fmt.pix.bytesperline);
  if (bytes_per_line_ == 0) bytes_per_line_ = width_ * v4l2_bytes_per_pixel(format_);
  bit_depth_ = format_ == V4l2Format::kGrey  ? 8
               : format_ == V4l2Format::kY10 ? 10
               : format_ == V4l2Format::kY12 ? 12
                                             : options_.y16_bits;
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(options_.buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  xioctl(VIDIOC_REQBUFS, &req, "VIDIOC_REQBUFS");
  if (req.count < 2)
    throw Error(ErrorCode::kDevice, "camera '" + path_ + "': driver granted fewer than 2 buffers");
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    xioctl(VIDIOC_QUERYBUF, &b, "VIDIOC_QUERYBUF");
    void* p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
    if (p == MAP_FAILED)
      throw Error(ErrorCode::kDevice, "camera '" + path_ + "': mmap: " + std::strerror(errno));
    buffers_.push_back({p, b.length});
  }
}

V4l2Camera::~V4l2Camera() {
  if (fd_ >= 0) {
    if (streaming_) {
      int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      ::ioctl(fd_, VIDIOC_STREAMOFF, &type);
    }
    for (const auto& b : buffers_) ::munmap(b.start, b.length);
    ::close(fd_);
  }
}

void V4l2Camera::xioctl(unsigned long request, void* arg, const char* what) {
  int r;
  do {
    r = ::ioctl(fd_, request, arg);
  } while (r < 0 && errno == EINTR);
  if (r < 0) {
    throw Error(ErrorCode::kDevice, "camera '" + path_ + "': " + what + ": " + std::strerror(errno));
  }
}

bool V4l2Camera::query_control(std::uint32_t id, ControlRange* range) {
  v4l2_queryctrl q{};
  q.id = id;
  if (::ioctl(fd_, VIDIOC_QUERYCTRL, &q) < 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED)) return false;
  *range = ControlRange{q.minimum, q.maximum, q.step > 0 ? q.step : 1, q.default_value};
  return true;
}

void V4l2Camera::set_control(std::uint32_t id, std::int64_t value, const char* what) {
  v4l2_control c{};
  c.id = id;
  c.value = static_cast<std::int32_t>(value);
  xioctl(VIDIOC_S_CTRL, &c, what);
}

std::int64_t V4l2Camera::get_control(std::uint32_t id, const char* what) {
  v4l2_control c{};
  c.id = id;
  xioctl(VIDIOC_G_CTRL, &c, what);
  return c.value;
}

CameraInfo V4l2Camera::info() const {
  return CameraInfo{card_, "v4l2 (" + driver_ + ")", bus_, width_, height_, bit_depth_};
}

void V4l2Camera::set_exposure_us(double exposure_us) {
  require(exposure_us > 0 && std::isfinite(exposure_us), "exposure_us", exposure_us, "must be > 0");
  ControlRange r;
  if (query_control(V4L2_CID_EXPOSURE_AUTO, &r)) {
    v4l2_control c{};
    c.id = V4L2_CID_EXPOSURE_AUTO;
    c.value = V4L2_EXPOSURE_MANUAL;
    ::ioctl(fd_, VIDIOC_S_CTRL, &c);  // some drivers only offer manual: failure is fine
  }
  if (query_control(V4L2_CID_EXPOSURE_ABSOLUTE, &r)) {
    set_control(V4L2_CID_EXPOSURE_ABSOLUTE, quantise_control(exposure_us / 100.0, r),
                "VIDIOC_S_CTRL exposure_absolute");
    exposure_us_ = 100.0 * static_cast<double>(
                               get_control(V4L2_CID_EXPOSURE_ABSOLUTE, "VIDIOC_G_CTRL exposure_absolute"));
  } else if (query_control(V4L2_CID_EXPOSURE, &r)) {
    set_control(V4L2_CID_EXPOSURE, quantise_control(exposure_us, r), "VIDIOC_S_CTRL exposure");
    exposure_us_ = static_cast<double>(get_control(V4L2_CID_EXPOSURE, "VIDIOC_G_CTRL exposure"));
  } else {
    throw Error(ErrorCode::kUnsupported, "camera '" + path_ + "' (" + card_ + ") has no exposure control");
  }
  // Frames exposed before the change are stale.
  drain();
  filter_.trigger(streaming_);
}

void V4l2Camera::drain() {
  if (!streaming_) return;
  for (;;) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (::ioctl(fd_, VIDIOC_DQBUF, &b) < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) return;  // nothing completed is left
      throw Error(ErrorCode::kDevice, "camera '" + path_ + "': VIDIOC_DQBUF: " + std::strerror(errno));
    }
    xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
  }
}

void V4l2Camera::set_gain(double gain) {
  require(gain > 0 && std::isfinite(gain), "gain", gain, "must be > 0");
  ControlRange r;
  std::uint32_t id = V4L2_CID_ANALOGUE_GAIN;
  if (!query_control(id, &r)) {
    id = V4L2_CID_GAIN;
    if (!query_control(id, &r)) {
      if (gain == 1.0) return;  // unity gain on a camera without a gain control
      throw Error(ErrorCode::kUnsupported, "camera '" + path_ + "' (" + card_ + ") has no gain control");
    }
  }
  ControlRange a;
  if (query_control(V4L2_CID_AUTOGAIN, &a)) {
    // With automatic gain on, the gain is the driver's (a volatile control), not the one set.
    set_control(V4L2_CID_AUTOGAIN, 0, "VIDIOC_S_CTRL autogain off");
  }
  const double unity = r.default_value > 0 ? static_cast<double>(r.default_value) : 1.0;
  set_control(id, quantise_control(gain * unity, r), "VIDIOC_S_CTRL gain");
  gain_ = static_cast<double>(get_control(id, "VIDIOC_G_CTRL gain")) / unity;
}

void V4l2Camera::start() {
  if (streaming_) return;
  for (std::size_t i = 0; i < buffers_.size(); ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = static_cast<std::uint32_t>(i);
    xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  xioctl(VIDIOC_STREAMON, &type, "VIDIOC_STREAMON");
  streaming_ = true;
}

void V4l2Camera::stop() {
  if (!streaming_) return;
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  xioctl(VIDIOC_STREAMOFF, &type, "VIDIOC_STREAMOFF");  // also dequeues every buffer
  streaming_ = false;
}

void V4l2Camera::software_trigger() {
  if (mode_ != TriggerMode::kSoftware) {
    throw Error(ErrorCode::kInvalidArgument,
                "camera '" + path_ + "': software_trigger() in external-trigger mode");
  }
  drain();
  filter_.trigger(streaming_);
}

Frame V4l2Camera::wait_frame(int timeout_ms) {
  if (!streaming_) start();
  const std::int64_t deadline = monotonic_now_ns() + static_cast<std::int64_t>(timeout_ms) * 1000000;
  for (;;) {
    const std::int64_t left_ms = (deadline - monotonic_now_ns()) / 1000000;
    if (left_ms < 0)
      throw Error(ErrorCode::kTimeout,
                  "camera '" + path_ + "': no frame within " + std::to_string(timeout_ms) + " ms");
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left_ms));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw Error(ErrorCode::kDevice, "camera '" + path_ + "': poll: " + std::strerror(errno));
    if (r == 0) continue;
    if (p.revents & (POLLERR | POLLHUP)) throw Error(ErrorCode::kDevice, "camera '" + path_ + "' went away");
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (::ioctl(fd_, VIDIOC_DQBUF, &b) < 0) {
      if (errno == EAGAIN || errno == EINTR) continue;
      throw Error(ErrorCode::kDevice, "camera '" + path_ + "': VIDIOC_DQBUF: " + std::strerror(errno));
    }
    const std::int64_t now = monotonic_now_ns();
    std::int64_t start_ns = now - static_cast<std::int64_t>(exposure_us_ * 1000);
    if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
      const std::int64_t ts =
          static_cast<std::int64_t>(b.timestamp.tv_sec) * 1000000000LL + b.timestamp.tv_usec * 1000LL;
      start_ns = (b.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE
                     ? ts
                     : ts - static_cast<std::int64_t>(exposure_us_ * 1000);
    }
    Frame f;
    const bool stale = mode_ == TriggerMode::kSoftware && !filter_.accept();
    const bool bad = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
    if (!stale && !bad) {
      try {
        f.pixels = unpack_v4l2_mono(static_cast<const std::uint8_t*>(buffers_.at(b.index).start), b.bytesused,
                                    format_, width_, height_, bytes_per_line_, bit_depth_);
      } catch (...) {
        // A frame the unpacking refuses goes back to the driver too, or the stream would run out of
        // buffers after as many refusals as it has.
        xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
        throw;
      }
      f.bit_depth = bit_depth_;
      f.exposure_us = exposure_us_ > 0 ? exposure_us_ : 1;
      f.gain = gain_;
      f.timestamp_ns = start_ns;
      f.sequence = b.sequence;
    }
    xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
    if (!stale && !bad) {
      ++sequence_;
      return f;
    }
  }
}

}  // namespace appfab::camera
