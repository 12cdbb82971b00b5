// V4L2: format unpacking, control quantisation, URIs, and opening nodes that are not cameras.
// (Streaming from a real driver runs against vivid in the virtual USB lab, hil/vlab.)
#include "appfab/camera/v4l2_camera.h"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cmath>
#include <functional>

#include "appfab/core/error.h"

#include "error_of.h"

namespace appfab::camera {
namespace {

using appfab::testing::error_of;

TEST(V4l2, UnpacksLittleEndianWordsWithRowPadding) {
  // 3x2 Y12 with 8 bytes per line (2 bytes of padding): values 0x0abc, 0x0fff, 1, / 2, 3, 4095.
  const std::vector<std::uint8_t> buf = {0xbc, 0x0a, 0xff, 0x0f, 0x01, 0x00, 0xee,
                                         0xee, 0x02, 0x00, 0x03, 0x00, 0xff, 0x0f};
  const Image16 img = unpack_v4l2_mono(buf.data(), buf.size(), V4l2Format::kY12, 3, 2, 8, 12);
  EXPECT_EQ(img.at(0, 0), 0x0abc);
  EXPECT_EQ(img.at(1, 0), 4095);
  EXPECT_EQ(img.at(2, 0), 1);
  EXPECT_EQ(img.at(0, 1), 2);
  EXPECT_EQ(img.at(2, 1), 4095);
  // The same bytes as Y16 with 16 significant bits.
  EXPECT_EQ(unpack_v4l2_mono(buf.data(), buf.size(), V4l2Format::kY16, 3, 2, 8, 16).at(0, 0), 0x0abc);
  // GREY: one byte per pixel.
  const std::vector<std::uint8_t> grey = {10, 20, 30, 40};
  const Image16 g = unpack_v4l2_mono(grey.data(), grey.size(), V4l2Format::kGrey, 2, 2, 2, 8);
  EXPECT_EQ(g.at(1, 1), 40);
  // Y10: a 12-bit value is out of range.
  EXPECT_NE(error_of([&] {
              unpack_v4l2_mono(buf.data(), buf.size(), V4l2Format::kY10, 3, 2, 8, 10);
            }).find("pixel (0, 0) = 2748 exceeds 10 bits"),
            std::string::npos);
  // Short buffers and bad strides.
  EXPECT_NE(
      error_of([&] { unpack_v4l2_mono(buf.data(), 10, V4l2Format::kY12, 3, 2, 8, 12); }).find("is short"),
      std::string::npos);
  EXPECT_NE(error_of([&] {
              unpack_v4l2_mono(buf.data(), buf.size(), V4l2Format::kY12, 3, 2, 4, 12);
            }).find("bytesperline"),
            std::string::npos);
}

TEST(V4l2, FourccsAndNames) {
  EXPECT_EQ(fourcc_of(V4l2Format::kY12), static_cast<std::uint32_t>(V4L2_PIX_FMT_Y12));
  EXPECT_EQ(v4l2_format_from_fourcc(V4L2_PIX_FMT_Y10), V4l2Format::kY10);
  EXPECT_NE(error_of([] { v4l2_format_from_fourcc(V4L2_PIX_FMT_YUYV); }).find("'YUYV'"), std::string::npos);
  EXPECT_EQ(v4l2_format_from_name("GREY"), V4l2Format::kGrey);
  EXPECT_THROW(v4l2_format_from_name("RGB3"), Error);
}

TEST(V4l2, ControlsAreQuantisedToTheDriversGrid) {
  const ControlRange r{1, 5000, 2, 100};     // exposure_absolute in 100 µs units, odd values only
  EXPECT_EQ(quantise_control(39.8, r), 39);  // 3.98 ms → nearest of 1, 3, 5, ...
  EXPECT_EQ(quantise_control(40.2, r), 41);
  EXPECT_EQ(quantise_control(0.1, r), 1);     // below the minimum
  EXPECT_EQ(quantise_control(1e9, r), 4999);  // above the maximum, on the grid
  EXPECT_THROW(quantise_control(std::nan(""), r), Error);
  EXPECT_THROW(quantise_control(1, ControlRange{5, 1, 1, 1}), Error);
}

TEST(V4l2, UrisAndNodesThatAreNotCameras) {
  const V4l2Uri a = parse_v4l2_uri("v4l2:/dev/video3");
  EXPECT_EQ(a.path, "/dev/video3");
  EXPECT_FALSE(a.format);
  const V4l2Uri b = parse_v4l2_uri("v4l2:name=vivid,format=Y12");
  EXPECT_EQ(b.name, "vivid");
  EXPECT_EQ(*b.format, V4l2Format::kY12);
  EXPECT_THROW(parse_v4l2_uri("usb:/dev/video0"), Error);
  EXPECT_THROW(parse_v4l2_uri("v4l2:name="), Error);
  EXPECT_THROW(parse_v4l2_uri("v4l2:/dev/video0,format=RGB"), Error);
  EXPECT_NE(error_of([] {
              V4l2Camera cam("v4l2:/nonexistent/video9");
            }).find("cannot open camera '/nonexistent/video9'"),
            std::string::npos);
  EXPECT_NE(error_of([] { V4l2Camera cam("v4l2:/dev/null"); }).find("'/dev/null' is not a V4L2 device"),
            std::string::npos);
  V4l2Options o;
  o.buffers = 1;
  EXPECT_THROW(o.validate(), Error);
}

// A free-running camera on the host clock: frame n is exposed over [n·P, n·P + E), completes at
// n·P + E and waits in the driver's queue; the driver stamps it on its own clock, `offset_s` from
// the host's (vivid's trail the host by 0.1–1.3 s under emulation). A software trigger at host time
// T drains the frames completed by T; the filter then judges the frames dequeued next, in order.
// Whatever the offset, the frame it accepts started at or after T, and it is at most the second
// frame to start after T.
TEST(V4l2, StaleFrameFilterPicksTheFirstFrameAfterTheTriggerWhateverTheClockOffset) {
  for (const double offset_s : {-1.3, -0.1, 0.0, 0.25}) {
    for (const double exposure_s : {0.004, 0.030, 0.033}) {
      const double period_s = 1.0 / 30;
      for (int i = 0; i < 200; ++i) {
        const double t = 0.5 + 0.00731 * i;  // trigger times all over the frame cycle
        // Frames completed by t (drained): n·P + E <= t.
        const int first_not_done = static_cast<int>(std::floor((t - exposure_s) / period_s)) + 1;
        StaleFrameFilter filter;
        filter.trigger(true);
        int accepted = -1;
        for (int n = first_not_done; n < first_not_done + 5 && accepted < 0; ++n) {
          const double driver_timestamp_s = n * period_s + offset_s;  // what the buffer carries
          (void)driver_timestamp_s;                                   // the filter needs none of it
          if (filter.accept()) accepted = n;
        }
        ASSERT_GE(accepted, 0);
        const double start_s = accepted * period_s;
        EXPECT_GE(start_s, t) << "offset " << offset_s << " exposure " << exposure_s << " trigger " << t;
        EXPECT_LE(start_s - t, 2 * period_s) << "offset " << offset_s << " trigger " << t;
      }
    }
  }
  // Before streaming no frame is in flight: the first frame is taken. settle_frames = 2 discards
  // two (a sensor that applies a new exposure one frame late); the filter re-arms per trigger.
  StaleFrameFilter f;
  f.trigger(false);
  EXPECT_TRUE(f.accept());
  StaleFrameFilter late(2);
  late.trigger(true);
  EXPECT_EQ(late.pending(), 2);
  EXPECT_FALSE(late.accept());
  EXPECT_FALSE(late.accept());
  EXPECT_TRUE(late.accept());
  EXPECT_TRUE(late.accept());
  late.trigger(true);
  EXPECT_FALSE(late.accept());
  EXPECT_THROW(StaleFrameFilter(0), Error);
  V4l2Options o;
  o.settle_frames = 9;
  EXPECT_THROW(o.validate(), Error);
  // The camera checks its options before anything else: the message names the option, not the filter.
  const std::string e = error_of([&] { V4l2Camera cam("v4l2:/nonexistent/video9", o); });
  EXPECT_NE(e.find("V4l2Options.settle_frames"), std::string::npos) << e;
}

}  // namespace
}  // namespace appfab::camera
