// V4l2Camera — a monochrome camera through Linux V4L2 (linux/videodev2.h): mmap streaming,
// GREY / Y10 / Y12 / Y16, exposure and gain through V4L2 controls, CLOCK_MONOTONIC timestamps.
//
// Contract
//   URIs: "v4l2:/dev/videoN" (a device node) or "v4l2:name=TEXT" (the first /dev/video* whose
//   VIDIOC_QUERYCAP card name contains TEXT); an optional ",format=Y12" (GREY, Y10, Y12, Y16)
//   forces the pixel format, otherwise the first the driver accepts of Y16, Y12, Y10, GREY.
//   Pixel layout (V4L2 spec, "Luma-only formats"): GREY 8 bit per byte; Y10/Y12 little-endian
//   16-bit words, value right-aligned, unused high bits 0; Y16 little-endian 16-bit words.
//   unpack_v4l2_mono honours bytesperline (row padding) and returns right-aligned DN with
//   bit_depth 8/10/12 or, for Y16, V4l2Options::y16_bits (a 12-bit scientific camera delivering
//   Y16 has y16_bits = 12 so that 4095 is its saturation).
//   Exposure: V4L2_CID_EXPOSURE_AUTO is set to manual, then V4L2_CID_EXPOSURE_ABSOLUTE (units of
//   100 µs, V4L2 spec) or else V4L2_CID_EXPOSURE (taken as µs) is set to the value quantised to
//   the control's [min, max] and step; the exposure actually set is read back into the frames.
//   Gain: V4L2_CID_ANALOGUE_GAIN or V4L2_CID_GAIN; gain 1 is the control's default value and the
//   control scales linearly (driver units are not standardised). set_gain() first switches
//   V4L2_CID_AUTOGAIN off where the driver has it, so the value read back is the one set.
//   Timestamps: the buffer's timestamp when the driver marks it CLOCK_MONOTONIC (start of
//   exposure when flagged SOE, else end of frame minus the exposure); otherwise the dequeue time
//   minus the exposure.
//   Trigger: kSoftware — the stream runs free; software_trigger() (and an exposure change) drains
//   every frame already completed and wait_frame then returns the first frame that started after
//   the trigger, chosen by dequeue order (StaleFrameFilter), never by comparing the driver's
//   timestamps with the host clock: vivid's trail the host by 0.1–1.3 s under emulation, and a
//   timestamp rule then took every frame for stale. kExternal — the camera is set up by its driver
//   to expose on the trigger line (the firmware's TRIGGER output); wait_frame returns frames in
//   delivery order.
//   Errors: Error(kNotFound) when no device matches; Error(kIo) naming the node when it cannot be
//   opened; Error(kUnsupported) when the node is not a V4L2 streaming capture device, no mono
//   format is accepted, or a control is missing; Error(kDevice) for a failing ioctl or a
//   vanished device (names the ioctl and errno); Error(kTimeout) from wait_frame; Error(kFormat)
//   from unpack_v4l2_mono for short buffers or values above the bit depth.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "appfab/camera/camera.h"

namespace appfab::camera {

enum class V4l2Format { kGrey, kY10, kY12, kY16 };

std::uint32_t fourcc_of(V4l2Format format);
V4l2Format v4l2_format_from_fourcc(std::uint32_t fourcc);   // Error(kUnsupported)
V4l2Format v4l2_format_from_name(const std::string& name);  // "GREY", "Y10", "Y12", "Y16"
const char* v4l2_format_name(V4l2Format format);
int v4l2_bytes_per_pixel(V4l2Format format);

Image16 unpack_v4l2_mono(const std::uint8_t* data, std::size_t bytes, V4l2Format format, int width_px,
                         int height_px, int bytes_per_line, int bit_depth);

struct ControlRange {
  std::int64_t minimum = 0, maximum = 0, step = 1, default_value = 0;
};
// Nearest value of the control's grid (minimum + k·step) within [minimum, maximum].
std::int64_t quantise_control(double value, const ControlRange& range);

struct V4l2Uri {
  std::string path;  // "/dev/video0", or empty when selecting by name
  std::string name;  // card name to search for
  std::optional<V4l2Format> format;
};
V4l2Uri parse_v4l2_uri(const std::string& uri);  // Error(kInvalidArgument) naming the URI

struct V4l2Options {
  int buffers = 4;        // mmap buffers, 2..32
  int y16_bits = 16;      // significant bits of Y16 data, 8..16
  int settle_frames = 1;  // frames discarded after a trigger's drain, 1..8 (StaleFrameFilter)
  void validate() const;
};

// Which frames of a free-running stream answer a software trigger (or an exposure change).
// Frames are exposed one after another, so once every completed frame has been dequeued (the
// drain) at most one frame is in flight, and it may have started before the trigger; every later
// frame started after it. trigger(streaming) is called after the drain; accept() is asked for each
// frame dequeued next, in order, and discards the first settle_frames of them (1: the one in
// flight; 2 for sensors that apply a new exposure a frame late). Before streaming starts no frame
// is in flight and none is discarded. No timestamps are involved, so no clock offset matters.
class StaleFrameFilter {
 public:
  explicit StaleFrameFilter(int settle_frames = 1);
  void trigger(bool streaming);
  bool accept();
  int pending() const { return skip_; }

 private:
  int settle_frames_;
  int skip_ = 0;
};

class V4l2Camera : public Camera {
 public:
  explicit V4l2Camera(const std::string& uri, const V4l2Options& options = {});
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  CameraInfo info() const override;
  void set_exposure_us(double exposure_us) override;
  void set_gain(double gain) override;
  void set_trigger_mode(TriggerMode mode) override { mode_ = mode; }
  void start() override;
  void stop() override;
  void software_trigger() override;
  Frame wait_frame(int timeout_ms) override;
  V4l2Format format() const { return format_; }
  const std::string& path() const { return path_; }

 private:
  struct Buffer {
    void* start = nullptr;
    std::size_t length = 0;
  };
  void xioctl(unsigned long request, void* arg, const char* what);
  void drain();  // dequeues and requeues every completed buffer (non-blocking)
  bool query_control(std::uint32_t id, ControlRange* range);
  void set_control(std::uint32_t id, std::int64_t value, const char* what);
  std::int64_t get_control(std::uint32_t id, const char* what);

  std::string path_, card_, driver_, bus_;
  V4l2Options options_;
  int fd_ = -1;
  V4l2Format format_ = V4l2Format::kY16;
  int width_ = 0, height_ = 0, bytes_per_line_ = 0, bit_depth_ = 16;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  TriggerMode mode_ = TriggerMode::kSoftware;
  double exposure_us_ = 0, gain_ = 1;
  StaleFrameFilter filter_;
  std::uint64_t sequence_ = 0;
};

}  // namespace appfab::camera
