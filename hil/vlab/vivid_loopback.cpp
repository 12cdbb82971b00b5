// vivid_loopback — the V4L2 camera (appfab::camera::V4l2Camera) against a real V4L2 driver: vivid
// inside the virtual USB lab (scenarios/70-vivid_loopback.sh).
//
// Frames of a known HDR bracket (Y16 container, 12 significant bits: a 12-bit scientific camera) are
// written to vivid's output node; vivid loops them back to its capture node (HDMI 0 -> HDMI 0,
// "Loop Video" on, "OSD Text Mode" None; notes/virtual-usb-lab.md pitfall 12). They are captured
// through V4l2Camera (format negotiation, mmap streaming, free-running delivery, CLOCK_MONOTONIC
// timestamps, the gain control; vivid has no exposure control, which must be refused with
// kUnsupported), compared bit for bit with what was written, and assembled to HDR (capture/hdr.h,
// spec §3.4: sum of unclipped pixels over total exposure time). The HDR rate is checked against
// the known radiance: raw_i = min(round(L·t_i), 4095), so |rate − L| <= 0.5·|U| / Σ_U t_i exactly;
// a stripe clipped in every exposure must be invalid and refused by require_valid().
//
// Then the camera's other mono formats, GREY, Y10 and Y12 (V4L2 spec, "Luma-only formats": GREY
// one byte per pixel; Y10/Y12 little-endian 16-bit words, value right-aligned, high bits 0), each
// where VIDIOC_ENUM_FMT lists it on both nodes (a format missing on either is a FAIL naming it):
// negotiated through the URI option format=NAME, the bit depth reported 8/10/12, a known frame
// covering 0 and full scale written in that packing comes back bit-exact after V4l2Camera's
// unpacking (right-aligned DN, unscaled, so the expected values are the ones written).
//
// Usage: vivid_loopback --cap /dev/videoN --out /dev/videoM [--png FILE]  (FILE: the captured HDR,
// log-scaled)
// Prints "CHECK <name> PASS|FAIL <detail>" and "METRIC <name> <value> <unit>"; exit 0 when all pass.
#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "appfab/camera/v4l2_camera.h"
#include "appfab/capture/hdr.h"
#include "appfab/core/error.h"
#include "appfab/io/png.h"

namespace {

using appfab::Error;
using appfab::ErrorCode;
namespace cam = appfab::camera;

int failures = 0;

void check(const std::string& name, bool ok, const std::string& detail) {
  std::printf("CHECK %s %s %s\n", name.c_str(), ok ? "PASS" : "FAIL", detail.c_str());
  std::fflush(stdout);
  if (!ok) ++failures;
}

int xioctl(int fd, unsigned long request, void* arg) {
  int r;
  do {
    r = ::ioctl(fd, request, arg);
  } while (r < 0 && errno == EINTR);
  return r;
}

void must(int fd, unsigned long request, void* arg, const std::string& what) {
  if (xioctl(fd, request, arg) < 0) throw Error(ErrorCode::kDevice, what + ": " + std::strerror(errno));
}

// Selects the input (capture) or output whose name is `name`.
void select_io(int fd, bool output, const std::string& name) {
  for (std::uint32_t i = 0; i < 16; ++i) {
    if (output) {
      v4l2_output o{};
      o.index = i;
      if (xioctl(fd, VIDIOC_ENUMOUTPUT, &o) < 0) break;
      if (name == reinterpret_cast<const char*>(o.name)) {
        int idx = static_cast<int>(i);
        must(fd, VIDIOC_S_OUTPUT, &idx, "VIDIOC_S_OUTPUT " + name);
        return;
      }
    } else {
      v4l2_input in{};
      in.index = i;
      if (xioctl(fd, VIDIOC_ENUMINPUT, &in) < 0) break;
      if (name == reinterpret_cast<const char*>(in.name)) {
        int idx = static_cast<int>(i);
        must(fd, VIDIOC_S_INPUT, &idx, "VIDIOC_S_INPUT " + name);
        return;
      }
    }
  }
  throw Error(ErrorCode::kNotFound, std::string(output ? "output" : "input") + " '" + name + "' not found");
}

// Sets the control called `name` (vivid's private controls have no fixed ids in the uapi headers).
bool set_named_control(int fd, const std::string& name, std::int32_t value) {
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  while (xioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
    if (name == reinterpret_cast<const char*>(q.name)) {
      v4l2_control c{};
      c.id = q.id;
      c.value = value;
      must(fd, VIDIOC_S_CTRL, &c, "VIDIOC_S_CTRL '" + name + "'");
      return true;
    }
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  return false;
}

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// vivid's output node, mmap streaming. Closing it releases its queue, so that the next format
// can be set.
struct Output {
  int fd = -1;
  std::vector<std::pair<void*, std::size_t>> bufs;
  std::uint32_t bytes_per_line = 0, size = 0;
  int bytes_per_pixel = 2;  // 1: GREY; 2: Y10, Y12, Y16 (little-endian words)
  Output() = default;
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;
  ~Output() {
    for (const auto& [p, n] : bufs) ::munmap(p, n);
    if (fd >= 0) ::close(fd);
  }
};

void fill(const Output& out, std::uint32_t index, const appfab::Image16& img) {
  auto* base = static_cast<std::uint8_t*>(out.bufs[index].first);
  for (int y = 0; y < img.height; ++y) {
    std::uint8_t* row = base + static_cast<std::size_t>(y) * out.bytes_per_line;
    for (int x = 0; x < img.width; ++x) {
      const std::uint16_t v = img.at(x, y);
      if (out.bytes_per_pixel == 1) {
        row[x] = static_cast<std::uint8_t>(v);  // GREY
        continue;
      }
      row[2 * x] = static_cast<std::uint8_t>(v & 0xff);  // Y10/Y12/Y16: little-endian words
      row[2 * x + 1] = static_cast<std::uint8_t>(v >> 8);
    }
  }
}

void queue(const Output& out, std::uint32_t index) {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = index;
  b.bytesused = out.size;
  b.field = V4L2_FIELD_NONE;
  must(out.fd, VIDIOC_QBUF, &b, "VIDIOC_QBUF (output)");
}

// Refills every output buffer vivid has finished with, keeping the output queue fed with `img`.
void feed(const Output& out, const appfab::Image16& img) {
  for (;;) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(out.fd, VIDIOC_DQBUF, &b) < 0) {
      if (errno == EAGAIN) return;
      throw Error(ErrorCode::kDevice, std::string("VIDIOC_DQBUF (output): ") + std::strerror(errno));
    }
    fill(out, b.index, img);
    queue(out, b.index);
  }
}

std::size_t differing(const appfab::Image16& a, const appfab::Image16& b) {
  if (a.width != b.width || a.height != b.height) return static_cast<std::size_t>(-1);
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) n += a.data[i] != b.data[i];
  return n;
}

v4l2_format capture_format(const std::string& cap_path) {
  v4l2_format cf{};
  cf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  const int fd = ::open(cap_path.c_str(), O_RDWR);
  if (fd < 0) throw Error(ErrorCode::kIo, "cannot open '" + cap_path + "': " + std::strerror(errno));
  must(fd, VIDIOC_G_FMT, &cf, "VIDIOC_G_FMT (capture)");
  ::close(fd);
  return cf;
}

// Opens vivid's output node and selects its output "HDMI 0".
void open_output(Output& out, const std::string& out_path) {
  out.fd = ::open(out_path.c_str(), O_RDWR | O_NONBLOCK);
  if (out.fd < 0) throw Error(ErrorCode::kIo, "cannot open '" + out_path + "': " + std::strerror(errno));
  select_io(out.fd, true, "HDMI 0");
}

// Sets the output to `format` at the capture's size and colorimetry (vivid loops only identical
// formats), maps its buffers and returns the format the driver set.
v4l2_format set_output_format(Output& out, const std::string& cap_path, cam::V4l2Format format) {
  const v4l2_format cf = capture_format(cap_path);
  v4l2_format of{};
  of.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  must(out.fd, VIDIOC_G_FMT, &of, "VIDIOC_G_FMT (output)");
  of.fmt.pix.width = cf.fmt.pix.width;
  of.fmt.pix.height = cf.fmt.pix.height;
  of.fmt.pix.pixelformat = cam::fourcc_of(format);
  of.fmt.pix.field = V4L2_FIELD_NONE;
  of.fmt.pix.bytesperline = 0;
  of.fmt.pix.colorspace = cf.fmt.pix.colorspace;
  of.fmt.pix.xfer_func = cf.fmt.pix.xfer_func;
  of.fmt.pix.ycbcr_enc = cf.fmt.pix.ycbcr_enc;
  of.fmt.pix.quantization = cf.fmt.pix.quantization;
  must(out.fd, VIDIOC_S_FMT, &of, std::string("VIDIOC_S_FMT (output ") + cam::v4l2_format_name(format) + ")");
  out.bytes_per_line = of.fmt.pix.bytesperline;
  out.size = of.fmt.pix.sizeimage;
  out.bytes_per_pixel = cam::v4l2_bytes_per_pixel(format);
  v4l2_requestbuffers req{};
  req.count = 4;
  req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  req.memory = V4L2_MEMORY_MMAP;
  must(out.fd, VIDIOC_REQBUFS, &req, "VIDIOC_REQBUFS (output)");
  for (std::uint32_t i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    must(out.fd, VIDIOC_QUERYBUF, &b, "VIDIOC_QUERYBUF (output)");
    void* p = ::mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, out.fd, b.m.offset);
    if (p == MAP_FAILED)
      throw Error(ErrorCode::kDevice, std::string("mmap (output): ") + std::strerror(errno));
    out.bufs.emplace_back(p, b.length);
  }
  return of;
}

// Queues every output buffer filled with `img` and starts the output stream.
void start_output(const Output& out, const appfab::Image16& img) {
  for (std::uint32_t i = 0; i < out.bufs.size(); ++i) {
    fill(out, i, img);
    queue(out, i);
  }
  int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  must(out.fd, VIDIOC_STREAMON, &type, "VIDIOC_STREAMON (output)");
}

int run(const std::string& cap_path, const std::string& out_path, const std::string& png_path) {
  // Routing: capture input HDMI 0 <- output HDMI 0, loopback on, no OSD text over the image.
  {
    const int fd = ::open(cap_path.c_str(), O_RDWR);
    if (fd < 0) throw Error(ErrorCode::kIo, "cannot open '" + cap_path + "': " + std::strerror(errno));
    select_io(fd, false, "HDMI 0");
    check("loop_video_control", set_named_control(fd, "Loop Video", 1), "'Loop Video' = 1 on " + cap_path);
    check("osd_control", set_named_control(fd, "OSD Text Mode", 2), "'OSD Text Mode' = 2 (None)");
    ::close(fd);  // vivid keeps input and controls across opens
  }
  Output out;
  open_output(out, out_path);

  // The camera: format negotiation picks the deepest mono format (Y16 first); 12 significant bits.
  cam::V4l2Options opt;
  opt.y16_bits = 12;
  cam::V4l2Camera camera("v4l2:" + cap_path, opt);
  const cam::CameraInfo info = camera.info();
  check("format_negotiation", camera.format() == cam::V4l2Format::kY16 && info.bit_depth == 12,
        std::string("format ") + cam::v4l2_format_name(camera.format()) + " " +
            std::to_string(info.width_px) + "x" + std::to_string(info.height_px) + " bit_depth " +
            std::to_string(info.bit_depth) + " card '" + info.name + "'");
  const int w = info.width_px, h = info.height_px;

  // The output format equals the capture's (vivid loops only identical formats and colorimetry).
  const v4l2_format of = set_output_format(out, cap_path, cam::V4l2Format::kY16);
  check("output_format",
        of.fmt.pix.pixelformat == V4L2_PIX_FMT_Y16 && static_cast<int>(of.fmt.pix.width) == w &&
            static_cast<int>(of.fmt.pix.height) == h,
        "output " + std::to_string(of.fmt.pix.width) + "x" + std::to_string(of.fmt.pix.height) +
            " bytesperline " + std::to_string(of.fmt.pix.bytesperline));

  // Controls: vivid has a gain control but no exposure control.
  try {
    camera.set_exposure_us(500);
    check("exposure_control", true, "set_exposure_us accepted");
  } catch (const Error& e) {
    check("exposure_control", e.code() == ErrorCode::kUnsupported,
          std::string("refused as expected on vivid: ") + e.what());
  }
  // Gain: 2 for the first frame of the bracket, 1 for the others; each frame carries what was read back.
  camera.set_gain(2.0);
  bool gain_ok = true;
  std::string gains;

  // The known scene: radiance L(x, y) in DN/s, a log ramp over three decades along x, modulated
  // along y, and a stripe (x < 16) so bright that every exposure clips.
  const std::vector<double> exposures_us = {50, 500, 5000};
  appfab::ImageF radiance(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      radiance.at(x, y) = x < 16
                              ? 1e9
                              : static_cast<float>(2e4 * std::pow(10.0, 3.0 * x / (w - 1)) *
                                                   (1.0 + 0.5 * std::sin(2 * std::numbers::pi * y / 97.0)));
  std::vector<appfab::Image16> written;
  for (double t : exposures_us) {
    appfab::Image16 img(w, h, 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img.at(x, y) = static_cast<std::uint16_t>(
            std::min(4095.0, std::round(static_cast<double>(radiance.at(x, y)) * t * 1e-6)));
    written.push_back(std::move(img));
  }

  // Free-running delivery order (kExternal), frames matched by content. (With the camera's first,
  // timestamp-based stale-frame filter, software-trigger mode once captured only 3 frames in 12 s:
  // vivid's timestamps trail the host clock under TCG. The software-trigger check after the
  // bracket guards the dequeue-order filter that replaced it.)
  camera.set_trigger_mode(cam::TriggerMode::kExternal);
  // Stream: keep the output queue fed with frame k until a capture equal to it arrives.
  start_output(out, written[0]);
  std::vector<cam::Frame> bracket;
  std::int64_t last_ts = 0;
  bool monotonic = true, in_past = true;
  int captured = 0;
  std::int64_t max_lag_ns = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < written.size(); ++k) {
    const std::int64_t deadline = now_ns() + 5000000000LL;
    std::size_t best = static_cast<std::size_t>(-1);
    bool got = false;
    while (!got && now_ns() < deadline) {
      feed(out, written[k]);
      cam::Frame f;
      try {
        f = camera.wait_frame(200);
      } catch (const Error& e) {
        if (e.code() == ErrorCode::kTimeout) continue;
        throw;
      }
      ++captured;
      if (f.timestamp_ns <= last_ts) monotonic = false;
      if (f.timestamp_ns > now_ns()) in_past = false;
      last_ts = f.timestamp_ns;
      max_lag_ns = std::max(max_lag_ns, now_ns() - f.timestamp_ns);
      const std::size_t d = differing(f.pixels, written[k]);
      best = std::min(best, d);
      if (d == 0) {
        gain_ok = gain_ok && std::fabs(f.gain - (k == 0 ? 2.0 : 1.0)) < 1e-9;
        gains += (gains.empty() ? "" : ", ") + std::to_string(f.gain);
        if (k == 0) camera.set_gain(1.0);
        f.exposure_us = exposures_us[k];  // vivid has no exposure control: the bracket's known times
        bracket.push_back(std::move(f));
        got = true;
      }
    }
    check("bitexact_" + std::to_string(static_cast<int>(exposures_us[k])) + "us", got,
          got ? "captured frame equals the written one (" + std::to_string(w * h) + " px)"
              : "no bit-exact frame in 5 s; fewest differing pixels " + std::to_string(best));
  }
  check("gain_control", gain_ok && !gains.empty(), "frames' gain (asked 2, 1, 1): " + gains);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Software trigger on a driver whose timestamps trail the host clock (METRIC
  // max_timestamp_lag_ms below): every trigger must still be answered, since the camera's
  // StaleFrameFilter goes by dequeue order after draining, never by comparing clocks. Whether the
  // answer shows the output's current picture is reported, not required: between triggers vivid's
  // output queue may run dry and the loop then shows vivid's own test pattern.
  camera.set_trigger_mode(cam::TriggerMode::kSoftware);
  const int triggers = 3;
  int answered = 0, current = 0;
  for (int i = 0; i < triggers; ++i) {
    const std::int64_t until = now_ns() + 300000000LL;
    while (now_ns() < until) {
      feed(out, written[2]);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    camera.software_trigger();
    try {
      const cam::Frame f = camera.wait_frame(5000);
      ++answered;
      if (differing(f.pixels, written[2]) == 0) ++current;
    } catch (const Error& e) {
      if (e.code() != ErrorCode::kTimeout) throw;
    }
  }
  check("software_trigger", answered == triggers,
        std::to_string(answered) + " of " + std::to_string(triggers) + " software triggers answered within 5 s (" +
            std::to_string(current) + " showing the output's current picture)");
  int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  must(out.fd, VIDIOC_STREAMOFF, &type, "VIDIOC_STREAMOFF (output)");
  camera.stop();
  check("timestamps", monotonic && in_past && captured > 0,
        std::to_string(captured) + " frames, CLOCK_MONOTONIC, strictly increasing and not in the future");
  std::printf("METRIC loopback_frames %d frames\nMETRIC loopback_seconds %.3f s\n", captured, secs);
  std::printf("METRIC max_timestamp_lag_ms %.3f ms\n", static_cast<double>(max_lag_ns) * 1e-6);
  if (bracket.size() != written.size()) return 1;

  // HDR assembly of the captured bracket against the known radiance.
  appfab::capture::HdrOptions ho;
  const appfab::capture::HdrImage hdr = appfab::capture::assemble_hdr(bracket, ho);
  std::size_t bad = 0, wrong_valid = 0;
  double max_rel = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool expect_valid = x >= 16;
      if ((hdr.valid.at(x, y) != 0) != expect_valid) {
        ++wrong_valid;
        continue;
      }
      if (!expect_valid) continue;
      const double l = radiance.at(x, y);
      double sum_t = 0;
      int n = 0;
      for (double t : exposures_us)
        if (std::round(l * t * 1e-6) < 4095) {
          sum_t += t * 1e-6;
          ++n;
        }
      const double err = std::fabs(hdr.rate_dn_per_s.at(x, y) - l);
      if (err > 0.5 * n / sum_t * (1 + 1e-6) + 1e-6 * l) ++bad;
      max_rel = std::max(max_rel, err / l);
    }
  check("hdr_radiance", bad == 0 && wrong_valid == 0,
        std::to_string(bad) + " pixels outside the quantisation bound, " + std::to_string(wrong_valid) +
            " with the wrong validity; max relative error " + std::to_string(max_rel));
  std::printf("METRIC hdr_max_relative_error %.3g 1\n", max_rel);
  if (!png_path.empty()) {  // the captured HDR, log10(rate) from 4 to 7.5 mapped to [0, 1]; invalid black
    appfab::ImageF view(w, h, 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        view.at(x, y) =
            hdr.valid.at(x, y)
                ? static_cast<float>((std::log10(std::max(1.0f, hdr.rate_dn_per_s.at(x, y))) - 4.0) / 3.5)
                : 0.0f;
    appfab::write_png(png_path, view);
  }
  bool refused = false;
  try {
    appfab::capture::require_valid(hdr, cam::Roi{0, 0, 32, 32}, "clipped stripe");
  } catch (const Error& e) {
    refused = e.code() == ErrorCode::kNumerical;
    std::printf("require_valid: %s\n", e.what());
  }
  check("hdr_refuses_clipped", refused,
        "require_valid on a region clipped in every exposure throws kNumerical");
  appfab::capture::require_valid(hdr, cam::Roi{16, 0, w - 16, h}, "ramp");
  return failures == 0 ? 0 : 1;
}

std::string fourcc_text(std::uint32_t f) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((f >> (8 * i)) & 0x7f);
    if (c != ' ') s += c;
  }
  return (f & (1u << 31)) ? s + "-BE" : s;  // V4L2_PIX_FMT_FLAG_BE
}

// The pixel formats VIDIOC_ENUM_FMT lists for `type` on `path` (printed as "ENUM_FMT ..." lines).
std::vector<std::uint32_t> enum_formats(const std::string& path, v4l2_buf_type type, const char* what) {
  const int fd = ::open(path.c_str(), O_RDWR);
  if (fd < 0) throw Error(ErrorCode::kIo, "cannot open '" + path + "': " + std::strerror(errno));
  std::vector<std::uint32_t> fourccs;
  std::string list;
  for (std::uint32_t i = 0;; ++i) {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = type;
    if (xioctl(fd, VIDIOC_ENUM_FMT, &d) < 0) break;
    fourccs.push_back(d.pixelformat);
    list += ' ';
    list += fourcc_text(d.pixelformat);
  }
  ::close(fd);
  std::printf("ENUM_FMT %s %s (%zu):%s\n", what, path.c_str(), fourccs.size(), list.c_str());
  return fourccs;
}

// One of GREY, Y10, Y12 through the loopback: negotiated by the URI option, the bit depth the V4L2
// spec gives the format, and a known frame back bit-exact after the camera's unpacking.
void loop_format(const std::string& cap_path, const std::string& out_path, cam::V4l2Format format,
                 int expected_bits) {
  const std::string name = cam::v4l2_format_name(format);
  Output out;
  open_output(out, out_path);
  cam::V4l2Camera camera("v4l2:" + cap_path + ",format=" + name);
  const cam::CameraInfo info = camera.info();
  const v4l2_format cf = capture_format(cap_path);
  check("format_negotiation_" + name,
        camera.format() == format && cf.fmt.pix.pixelformat == cam::fourcc_of(format) &&
            info.bit_depth == expected_bits,
        std::string("format ") + cam::v4l2_format_name(camera.format()) + " " +
            std::to_string(info.width_px) + "x" + std::to_string(info.height_px) + " bytesperline " +
            std::to_string(cf.fmt.pix.bytesperline) + " bit_depth " + std::to_string(info.bit_depth) +
            " (expected " + std::to_string(expected_bits) + ")");
  const int w = info.width_px, h = info.height_px;
  const v4l2_format of = set_output_format(out, cap_path, format);
  check("output_format_" + name,
        of.fmt.pix.pixelformat == cam::fourcc_of(format) && static_cast<int>(of.fmt.pix.width) == w &&
            static_cast<int>(of.fmt.pix.height) == h,
        "output " + fourcc_text(of.fmt.pix.pixelformat) + " " + std::to_string(of.fmt.pix.width) + "x" +
            std::to_string(of.fmt.pix.height) + " bytesperline " + std::to_string(of.fmt.pix.bytesperline));

  // The known frame: every value of the format's range along the rows (both bytes of a word vary),
  // shifted per row, with 0 and full scale at the start of the first row. The camera returns
  // right-aligned DN unscaled, so what was written is what must come back.
  const int full_scale = (1 << expected_bits) - 1;
  appfab::Image16 written(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      written.at(x, y) = static_cast<std::uint16_t>((x * 7 + y * 131 + ((x ^ y) & 0x55)) % (full_scale + 1));
  written.at(0, 0) = 0;
  written.at(1, 0) = static_cast<std::uint16_t>(full_scale);

  camera.set_trigger_mode(cam::TriggerMode::kExternal);  // free-running delivery order
  start_output(out, written);
  const std::int64_t deadline = now_ns() + 5000000000LL;
  std::size_t best = static_cast<std::size_t>(-1);
  int frames = 0, refused = 0, frame_bits = -1;
  std::string refusal;
  bool got = false;
  while (!got && now_ns() < deadline) {
    feed(out, written);
    cam::Frame f;
    try {
      f = camera.wait_frame(200);
    } catch (const Error& e) {
      if (e.code() == ErrorCode::kTimeout) continue;
      if (e.code() != ErrorCode::kFormat) throw;
      ++refused;  // a value above the format's bit depth: reported, never a pass
      refusal = e.what();
      continue;
    }
    ++frames;
    const std::size_t d = differing(f.pixels, written);
    best = std::min(best, d);
    if (d == 0) {
      got = true;
      frame_bits = f.bit_depth;
    }
  }
  // Frames the unpacking refuses (a value above the bit depth: kFormat) must not cost the stream its
  // buffers: after more refusals than the camera has buffers, a good frame still comes through.
  int bad_refused = 0;
  bool recovered = false;
  if (got && expected_bits > 8 && expected_bits < 16) {
    appfab::Image16 bad = written;
    bad.at(2, 0) = 0xffff;
    const int wanted = 3 * cam::V4l2Options{}.buffers;
    const std::int64_t bad_deadline = now_ns() + 5000000000LL;
    while (bad_refused < wanted && now_ns() < bad_deadline) {
      feed(out, bad);
      try {
        camera.wait_frame(200);
      } catch (const Error& e) {
        if (e.code() == ErrorCode::kFormat) ++bad_refused;
        else if (e.code() != ErrorCode::kTimeout) throw;
      }
    }
    const std::int64_t good_deadline = now_ns() + 5000000000LL;
    while (!recovered && now_ns() < good_deadline) {
      feed(out, written);
      try {
        recovered = differing(camera.wait_frame(200).pixels, written) == 0;
      } catch (const Error& e) {
        if (e.code() != ErrorCode::kTimeout && e.code() != ErrorCode::kFormat) throw;
      }
    }
    check("refused_frames_keep_streaming_" + name, bad_refused >= wanted && recovered,
          std::to_string(bad_refused) + " frame(s) with a value above " + std::to_string(expected_bits) +
              " bits refused (kFormat; wanted " + std::to_string(wanted) + ", 3 x the camera's buffers), then " +
              (recovered ? "the good frame came through bit-exact" : "no good frame in 5 s: the stream stalled"));
  }
  int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  must(out.fd, VIDIOC_STREAMOFF, &type, "VIDIOC_STREAMOFF (output)");
  camera.stop();
  const std::string refused_text =
      refused ? "; " + std::to_string(refused) + " frame(s) refused by the unpacking: " + refusal : "";
  check("bitexact_" + name, got && frame_bits == expected_bits,
        got ? "captured frame equals the written one (" + std::to_string(w * h) + " px, 0.." +
                  std::to_string(full_scale) + ") after " + std::to_string(frames) +
                  " frame(s), frame bit_depth " + std::to_string(frame_bits) + refused_text
            : "no bit-exact frame in 5 s (" + std::to_string(frames) + " frames); fewest differing pixels " +
                  std::to_string(best) + refused_text);
}

// GREY, Y10 and Y12 where vivid lists them on both nodes; a format missing on either is a FAIL.
void loop_other_formats(const std::string& cap_path, const std::string& out_path) {
  const std::vector<std::uint32_t> on_cap = enum_formats(cap_path, V4L2_BUF_TYPE_VIDEO_CAPTURE, "capture");
  const std::vector<std::uint32_t> on_out = enum_formats(out_path, V4L2_BUF_TYPE_VIDEO_OUTPUT, "output");
  const auto lists = [](const std::vector<std::uint32_t>& v, std::uint32_t f) {
    return std::find(v.begin(), v.end(), f) != v.end();
  };
  // Bit depths from the V4L2 spec's luma-only formats (GREY 8, Y10 10, Y12 12 significant bits).
  const std::pair<cam::V4l2Format, int> formats[] = {
      {cam::V4l2Format::kGrey, 8}, {cam::V4l2Format::kY10, 10}, {cam::V4l2Format::kY12, 12}};
  for (const auto& [format, bits] : formats) {
    const std::string name = cam::v4l2_format_name(format);
    const bool c = lists(on_cap, cam::fourcc_of(format)), o = lists(on_out, cam::fourcc_of(format));
    check("offered_" + name, c && o,
          name + (c ? " listed" : " NOT listed") + " on the capture node, " + (o ? "listed" : "NOT listed") +
              " on the output node (VIDIOC_ENUM_FMT)");
    if (!c || !o) continue;
    try {
      loop_format(cap_path, out_path, format, bits);
    } catch (const std::exception& e) {
      check("loopback_" + name, false, e.what());
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string cap, out, png;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--cap")
      cap = argv[i + 1];
    else if (a == "--out")
      out = argv[i + 1];
    else if (a == "--png")
      png = argv[i + 1];
    else {
      std::fprintf(stderr, "vivid_loopback: unknown option '%s'\n", a.c_str());
      return 2;
    }
  }
  if (cap.empty() || out.empty()) {
    std::fprintf(stderr, "usage: vivid_loopback --cap /dev/videoN --out /dev/videoM [--png FILE]\n");
    return 2;
  }
  int rc = 1;
  try {
    rc = run(cap, out, png);
  } catch (const std::exception& e) {
    check("vivid_loopback", false, e.what());
  }
  try {
    loop_other_formats(cap, out);
  } catch (const std::exception& e) {
    check("other_formats", false, e.what());
  }
  std::printf("vivid_loopback: %d failed check(s)\n", failures);
  return rc == 0 && failures == 0 ? 0 : 1;
}
