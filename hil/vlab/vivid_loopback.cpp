// vivid_loopback — the V4L2 camera (appfab::camera::V4l2Camera) against a real V4L2 driver: vivid
// inside the virtual USB lab (scenarios/70-vivid_loopback.sh).
//
// Frames of a known HDR bracket (Y16 container, 12 significant bits: a 12-bit scientific camera) are
// written to vivid's output node; vivid loops them back to its capture node (HDMI 0 -> HDMI 0,
// "Loop Video" on, "OSD Text Mode" None; notes/virtual-usb-lab.md pitfall 12). They are captured
// through V4l2Camera (format negotiation, mmap streaming, software trigger, CLOCK_MONOTONIC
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
// unpacking (right-aligned DN, unscaled, so the expected values are the ones written); for Y10 and
// Y12, frames with a value above the bit depth are refused (kFormat) and the stream keeps going.
//
// No check depends on how fast the guest runs. (Under TCG the guest's speed follows the host's
// load. The output used to be kept fed by refilling every buffer vivid had retired until none was
// left; vivid retires one every 16.7 ms at HDMI 720p60, a refill took the guest about 115 ms with
// the host's load average at 19, so that loop never ended: the bracket stalled after its first
// picture, and the frames that did come were stale ones, up to 21 s old.) A picture is put on the
// output by restarting the output stream with only that picture queued (VIDIOC_STREAMOFF hands
// every buffer back; vivid's output thread retires a buffer only while another is queued, so the
// loop never runs dry and never shows an older picture), then V4l2Camera::software_trigger() drains
// every completed capture frame and skips the one in flight. vivid fills a capture buffer under the
// device lock that the output's VIDIOC_STREAMON also takes, so the first frame the camera then
// returns was filled after the restart: it must be the picture, bit for bit, the first time — there
// is no "until one matches". The waits are for frames (events); their limit, --frame-timeout-s
// (default 60), only tells a stalled stream from a slow one. Every frame is logged (FRAME lines:
// sequence, arrival, timestamp, content) with METRIC lines for the guest's measured frame interval.
//
// Usage: vivid_loopback --cap /dev/videoN --out /dev/videoM [--png FILE] [--frame-timeout-s S]
//   FILE: the captured HDR, log-scaled
// Prints "CHECK <name> PASS|FAIL <detail>", "FRAME ..." and "METRIC <name> <value> <unit>"; exit 0
// when all checks pass.
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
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
int frame_timeout_ms = 60000;  // --frame-timeout-s: tells a stalled stream from a slow one
std::int64_t program_start_ns = 0;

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

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

double ms(std::int64_t ns) { return static_cast<double>(ns) * 1e-6; }

// Where the time goes in the guest (PHASE lines in the log).
void phase(const std::string& name) {
  std::printf("PHASE %s at +%.2f s\n", name.c_str(), ms(now_ns() - program_start_ns) * 1e-3);
  std::fflush(stdout);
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

std::size_t differing(const appfab::Image16& a, const appfab::Image16& b) {
  if (a.width != b.width || a.height != b.height) return static_cast<std::size_t>(-1);
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) n += a.data[i] != b.data[i];
  return n;
}

// A picture the output may be showing, by name (for the FRAME lines).
struct Picture {
  std::string name;
  const appfab::Image16* image;
};

v4l2_format capture_format(const std::string& cap_path) {
  v4l2_format cf{};
  cf.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  const int fd = ::open(cap_path.c_str(), O_RDWR);
  if (fd < 0) throw Error(ErrorCode::kIo, "cannot open '" + cap_path + "': " + std::strerror(errno));
  must(fd, VIDIOC_G_FMT, &cf, "VIDIOC_G_FMT (capture)");
  ::close(fd);
  return cf;
}

// The capture's nominal frame period (VIDIOC_G_PARM; vivid derives it from the DV timings).
std::int64_t capture_frame_period_ns(const std::string& cap_path) {
  const int fd = ::open(cap_path.c_str(), O_RDWR);
  if (fd < 0) throw Error(ErrorCode::kIo, "cannot open '" + cap_path + "': " + std::strerror(errno));
  v4l2_streamparm p{};
  p.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  const int r = xioctl(fd, VIDIOC_G_PARM, &p);
  ::close(fd);
  const v4l2_fract t = p.parm.capture.timeperframe;
  if (r < 0 || t.numerator == 0 || t.denominator == 0)
    throw Error(ErrorCode::kDevice, "VIDIOC_G_PARM (capture " + cap_path + "): no frame period");
  return static_cast<std::int64_t>(1e9 * t.numerator / t.denominator);
}

// vivid's output node, mmap streaming. Closing it releases its queue, so that the next format
// can be set.
struct Output {
  int fd = -1;
  std::vector<std::pair<void*, std::size_t>> bufs;
  std::uint32_t bytes_per_line = 0, size = 0;
  int bytes_per_pixel = 2;  // 1: GREY; 2: Y10, Y12, Y16 (little-endian words)
  bool streaming = false;
  Output() = default;
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;
  ~Output() {
    if (streaming) {
      int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
      xioctl(fd, VIDIOC_STREAMOFF, &type);
    }
    for (const auto& [p, n] : bufs) ::munmap(p, n);
    if (fd >= 0) ::close(fd);
  }

  void fill(std::uint32_t index, const appfab::Image16& img) const {
    auto* base = static_cast<std::uint8_t*>(bufs[index].first);
    for (int y = 0; y < img.height; ++y) {
      std::uint8_t* row = base + static_cast<std::size_t>(y) * bytes_per_line;
      for (int x = 0; x < img.width; ++x) {
        const std::uint16_t v = img.at(x, y);
        if (bytes_per_pixel == 1) {
          row[x] = static_cast<std::uint8_t>(v);  // GREY
          continue;
        }
        row[2 * x] = static_cast<std::uint8_t>(v & 0xff);  // Y10/Y12/Y16: little-endian words
        row[2 * x + 1] = static_cast<std::uint8_t>(v >> 8);
      }
    }
  }

  void stop() {
    if (!streaming) return;
    int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    must(fd, VIDIOC_STREAMOFF, &type, "VIDIOC_STREAMOFF (output)");  // hands every buffer back
    streaming = false;
  }

  // Shows `img` from now on: the output stream restarted with every buffer holding `img`. vivid
  // retires an output buffer only while another is queued, so its loop copies `img` until the
  // next show() — however slowly the guest runs.
  void show(const appfab::Image16& img) {
    stop();
    for (std::uint32_t i = 0; i < bufs.size(); ++i) {
      fill(i, img);
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      b.bytesused = size;
      b.field = V4L2_FIELD_NONE;
      must(fd, VIDIOC_QBUF, &b, "VIDIOC_QBUF (output)");
    }
    int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    must(fd, VIDIOC_STREAMON, &type, "VIDIOC_STREAMON (output)");
    streaming = true;
  }
};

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

// One capture stream: every frame it delivered is logged, and its timestamps are checked without
// reference to how fast frames came.
class Stream {
 public:
  Stream(std::string name, cam::V4l2Camera& camera, const std::string& cap_path)
      : name_(std::move(name)), camera_(camera), period_ns_(capture_frame_period_ns(cap_path)) {}

  enum class Got { kFrame, kRefused, kStalled };
  struct Arrival {
    Got got = Got::kStalled;
    cam::Frame frame;
    std::string error;  // kRefused / kStalled: the camera's message
  };

  // The camera's next frame (an event): a frame, a frame its unpacking refused (kFormat), or none
  // within frame_timeout_ms (the stream stalled). `expected` is what the output shows; `others`
  // name what else it could be, for the FRAME line.
  Arrival next(const std::string& phase, const appfab::Image16& expected,
               const std::vector<Picture>& others) {
    if (start_ns_ == 0) start_ns_ = now_ns();  // before the first wait_frame starts the stream
    const std::int64_t asked = now_ns();
    Arrival a;
    try {
      a.frame = camera_.wait_frame(frame_timeout_ms);
      a.got = Got::kFrame;
    } catch (const Error& e) {
      if (e.code() != ErrorCode::kFormat && e.code() != ErrorCode::kTimeout) throw;
      a.got = e.code() == ErrorCode::kFormat ? Got::kRefused : Got::kStalled;
      a.error = e.what();
    }
    const std::int64_t dq = now_ns();
    if (a.got == Got::kStalled) {
      std::printf("FRAME %s %s: none within %d ms (%s)\n", name_.c_str(), phase.c_str(), frame_timeout_ms,
                  a.error.c_str());
      return a;
    }
    ++delivered_;
    if (first_dq_ns_ == 0) first_dq_ns_ = dq;
    last_dq_ns_ = dq;
    max_wait_ns_ = std::max(max_wait_ns_, dq - asked);
    if (a.got == Got::kRefused) {
      std::printf("FRAME %s %s: refused at +%.1f ms (waited %.1f ms): %s\n", name_.c_str(), phase.c_str(),
                  ms(dq - program_start_ns), ms(dq - asked), a.error.c_str());
      return a;
    }
    const cam::Frame& f = a.frame;
    // CLOCK_MONOTONIC, strictly increasing, and inside the stream's life: not before the stream
    // was started, and not after the dequeue by more than vivid's nominal stamping allows (it
    // stamps the frame's slot time rounded to the nearest slot plus 0.9 of a period for the end of
    // frame: up to 1.4 periods ahead of the fill, and a jiffy of rounding).
    if (frames_ > 0 && f.timestamp_ns <= last_ts_) increasing_ = false;
    const std::int64_t ahead_limit = 2 * period_ns_ + 10000000LL;
    if (f.timestamp_ns < start_ns_ || f.timestamp_ns > dq + ahead_limit) in_window_ = false;
    last_ts_ = f.timestamp_ns;
    ++frames_;
    max_lag_ns_ = std::max(max_lag_ns_, dq - f.timestamp_ns);
    min_lag_ns_ = std::min(min_lag_ns_, dq - f.timestamp_ns);
    const std::size_t d = differing(f.pixels, expected);
    std::string content = d == 0 ? "bit-exact" : std::to_string(d) + " px differ from the picture shown";
    if (d != 0) {
      for (const Picture& p : others)
        if (differing(f.pixels, *p.image) == 0) content += ", equals " + p.name;
    }
    std::printf(
        "FRAME %s %s: seq %llu at +%.1f ms (waited %.1f ms), timestamp %.1f ms before the dequeue, gain %g: "
        "%s\n",
        name_.c_str(), phase.c_str(), static_cast<unsigned long long>(f.sequence), ms(dq - program_start_ns),
        ms(dq - asked), ms(dq - f.timestamp_ns), f.gain, content.c_str());
    std::fflush(stdout);
    return a;
  }

  // The timestamp check and the stream's METRIC lines.
  void report() {
    check("timestamps" + (name_ == "Y16" ? std::string() : "_" + name_),
          increasing_ && in_window_ && frames_ > 0,
          std::to_string(frames_) + " frames, CLOCK_MONOTONIC, " +
              (increasing_ ? "strictly increasing" : "NOT strictly increasing") + ", " +
              (in_window_ ? "all" : "NOT all") +
              " between the stream's start and 2 frame periods + 10 ms after their dequeue (period " +
              std::to_string(ms(period_ns_)) + " ms)");
    // The guest's measured speed: frames delivered (refused ones included), the longest wait for
    // one, and how far the frames' timestamps trailed their dequeue.
    std::printf("METRIC %s_frames %d frames\n", name_.c_str(), delivered_);
    std::printf("METRIC %s_seconds %.3f s\n", name_.c_str(), ms(last_dq_ns_ - first_dq_ns_) * 1e-3);
    std::printf("METRIC %s_max_frame_wait_ms %.1f ms\n", name_.c_str(), ms(max_wait_ns_));
    if (frames_ > 0) {
      std::printf("METRIC %s_min_timestamp_lag_ms %.1f ms\n", name_.c_str(), ms(min_lag_ns_));
      std::printf("METRIC %s_max_timestamp_lag_ms %.1f ms\n", name_.c_str(), ms(max_lag_ns_));
    }
  }

 private:
  std::string name_;
  cam::V4l2Camera& camera_;
  std::int64_t period_ns_;
  std::int64_t start_ns_ = 0, first_dq_ns_ = 0, last_dq_ns_ = 0, last_ts_ = 0, max_wait_ns_ = 0;
  std::int64_t max_lag_ns_ = std::numeric_limits<std::int64_t>::min();
  std::int64_t min_lag_ns_ = std::numeric_limits<std::int64_t>::max();
  int frames_ = 0, delivered_ = 0;
  bool increasing_ = true, in_window_ = true;
};

std::string what_came(const Stream::Arrival& a, const appfab::Image16& expected) {
  switch (a.got) {
    case Stream::Got::kStalled: return "no frame: the stream stalled (" + a.error + ")";
    case Stream::Got::kRefused: return "the frame was refused: " + a.error;
    case Stream::Got::kFrame: break;
  }
  const std::size_t d = differing(a.frame.pixels, expected);
  return d == 0 ? "bit-exact (" + std::to_string(expected.data.size()) + " px)"
                : std::to_string(d) + " of " + std::to_string(expected.data.size()) + " px differ";
}

bool exact(const Stream::Arrival& a, const appfab::Image16& expected) {
  return a.got == Stream::Got::kFrame && differing(a.frame.pixels, expected) == 0;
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
  // (Separable, so that the guest computes w + h transcendentals, not w·h: under TCG each costs
  // microseconds.)
  const std::vector<double> exposures_us = {50, 500, 5000};
  std::vector<double> ramp(w), modulation(h);
  for (int x = 0; x < w; ++x) ramp[x] = 2e4 * std::pow(10.0, 3.0 * x / (w - 1));
  for (int y = 0; y < h; ++y) modulation[y] = 1.0 + 0.5 * std::sin(2 * std::numbers::pi * y / 97.0);
  appfab::ImageF radiance(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      radiance.at(x, y) = x < 16 ? 1e9f : static_cast<float>(ramp[x] * modulation[y]);
  std::vector<appfab::Image16> written;
  std::vector<Picture> pictures;
  for (double t : exposures_us) {
    appfab::Image16 img(w, h, 1);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img.at(x, y) = static_cast<std::uint16_t>(
            std::min(4095.0, std::round(static_cast<double>(radiance.at(x, y)) * t * 1e-6)));
    written.push_back(std::move(img));
  }
  for (std::size_t k = 0; k < written.size(); ++k)
    pictures.push_back(
        {"the " + std::to_string(static_cast<int>(exposures_us[k])) + " us picture", &written[k]});

  phase("Y16 pictures computed");
  // The bracket, one exposure at a time: show it, trigger, and the frame that answers the trigger
  // must be it. (Software-trigger mode, the camera's default.)
  Stream stream("Y16", camera, cap_path);
  std::vector<cam::Frame> bracket;
  for (std::size_t k = 0; k < written.size(); ++k) {
    const std::string name = "bitexact_" + std::to_string(static_cast<int>(exposures_us[k])) + "us";
    out.show(written[k]);
    camera.software_trigger();
    Stream::Arrival a = stream.next(name, written[k], pictures);
    check(name, exact(a, written[k]),
          "the frame answering the trigger after the output showed it: " + what_came(a, written[k]));
    if (a.got != Stream::Got::kFrame) continue;
    gain_ok = gain_ok && std::fabs(a.frame.gain - (k == 0 ? 2.0 : 1.0)) < 1e-9;
    gains += (gains.empty() ? "" : ", ") + std::to_string(a.frame.gain);
    if (k == 0) camera.set_gain(1.0);
    a.frame.exposure_us = exposures_us[k];  // vivid has no exposure control: the bracket's known times
    bracket.push_back(std::move(a.frame));
  }
  check("gain_control", gain_ok && bracket.size() == written.size(),
        "frames' gain (asked 2, 1, 1): " + gains);

  // Software trigger with the output unchanged: every trigger is answered by the output's picture,
  // and by a frame at least two sequence numbers after the previous answer (the camera's
  // StaleFrameFilter goes by dequeue order: it drains what completed and skips the frame in
  // flight; it never compares the driver's clock with the host's).
  const int triggers = 3;
  int answered = 0, current = 0, skipped_ok = 0;
  std::uint64_t previous = bracket.empty() ? 0 : bracket.back().sequence;
  bool have_previous = !bracket.empty();
  for (int i = 0; i < triggers; ++i) {
    camera.software_trigger();
    const Stream::Arrival a = stream.next("software_trigger_" + std::to_string(i + 1), written[2], pictures);
    if (a.got != Stream::Got::kFrame) continue;
    ++answered;
    current += differing(a.frame.pixels, written[2]) == 0;
    skipped_ok += !have_previous || a.frame.sequence >= previous + 2;
    previous = a.frame.sequence;
    have_previous = true;
  }
  check("software_trigger", answered == triggers && current == triggers && skipped_ok == triggers,
        std::to_string(answered) + " of " + std::to_string(triggers) + " software triggers answered, " +
            std::to_string(current) + " with the output's picture bit-exact, " + std::to_string(skipped_ok) +
            " by a frame at least 2 sequence numbers after the previous answer");
  out.stop();
  camera.stop();
  stream.report();
  phase("Y16 frames captured");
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
  phase("HDR checked");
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
  phase("HDR written");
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
  appfab::Image16 bad = written;  // a value above the bit depth (Y10/Y12 only)
  bad.at(2, 0) = 0xffff;
  const std::vector<Picture> pictures = {{"the known frame", &written}, {"the out-of-range frame", &bad}};

  // The output shows the known frame before the capture stream starts (the camera's first
  // wait_frame), so the stream's first frame must be it.
  Stream stream(name, camera, cap_path);
  out.show(written);
  const Stream::Arrival first = stream.next("bitexact_" + name, written, pictures);
  check("bitexact_" + name, exact(first, written) && first.frame.bit_depth == expected_bits,
        "the stream's first frame: " + what_came(first, written) + " (0.." + std::to_string(full_scale) +
            "), frame bit_depth " +
            std::to_string(first.got == Stream::Got::kFrame ? first.frame.bit_depth : -1));

  // Frames the unpacking refuses (a value above the bit depth: kFormat) must not cost the stream its
  // buffers: after more refusals than the camera has buffers, the known frame still comes through.
  if (first.got == Stream::Got::kFrame && expected_bits > 8 && expected_bits < 16) {
    const int wanted = 3 * cam::V4l2Options{}.buffers;
    int refused = 0, accepted = 0;
    std::string stalled;
    out.show(bad);
    camera.software_trigger();
    while (refused < wanted && stalled.empty()) {
      const Stream::Arrival a =
          stream.next("out_of_range_" + name + "_" + std::to_string(refused + 1), bad, pictures);
      if (a.got == Stream::Got::kRefused)
        ++refused;
      else if (a.got == Stream::Got::kFrame)
        ++accepted;  // a value above the bit depth got through
      else
        stalled = a.error;
      if (accepted > 0) break;
    }
    out.show(written);
    camera.software_trigger();
    const Stream::Arrival good = stalled.empty() && accepted == 0
                                     ? stream.next("recovered_" + name, written, pictures)
                                     : Stream::Arrival{};
    check("refused_frames_keep_streaming_" + name, refused == wanted && accepted == 0 && exact(good, written),
          std::to_string(refused) + " frame(s) with a value above " + std::to_string(expected_bits) +
              " bits refused (kFormat; wanted " + std::to_string(wanted) + ", 3 x the camera's buffers)" +
              (accepted ? ", one ACCEPTED" : "") +
              (stalled.empty() ? "" : ", then the stream stalled: " + stalled) + "; then the known frame: " +
              (stalled.empty() && accepted == 0 ? what_came(good, written) : std::string("not tried")));
  }
  out.stop();
  camera.stop();
  stream.report();
  phase(name + " done");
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
  program_start_ns = now_ns();
  std::string cap, out, png;
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "vivid_loopback: option '%s' needs a value\n", a.c_str());
      return 2;
    }
    const std::string v = argv[i + 1];
    if (a == "--cap") {
      cap = v;
    } else if (a == "--out") {
      out = v;
    } else if (a == "--png") {
      png = v;
    } else if (a == "--frame-timeout-s") {
      char* end = nullptr;
      const double s = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(s >= 1 && s <= 3600)) {
        std::fprintf(stderr,
                     "vivid_loopback: --frame-timeout-s '%s': must be a number of seconds in 1..3600\n",
                     v.c_str());
        return 2;
      }
      frame_timeout_ms = static_cast<int>(s * 1000);
    } else {
      std::fprintf(stderr, "vivid_loopback: unknown option '%s'\n", a.c_str());
      return 2;
    }
  }
  if (cap.empty() || out.empty()) {
    std::fprintf(
        stderr,
        "usage: vivid_loopback --cap /dev/videoN --out /dev/videoM [--png FILE] [--frame-timeout-s S]\n");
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
  std::printf("vivid_loopback: %d failed check(s) in %.1f s\n", failures,
              ms(now_ns() - program_start_ns) * 1e-3);
  return rc == 0 && failures == 0 ? 0 : 1;
}
