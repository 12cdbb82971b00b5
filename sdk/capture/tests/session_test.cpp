#include "appfab/capture/session.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "appfab/camera/virtual_camera.h"
#include "appfab/capture/replay_camera.h"
#include "appfab/capture/runner.h"
#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "error_of.h"
#include "json_reader_cases.h"
#include "temp_dir.h"

namespace appfab::capture {
namespace {
namespace fs = std::filesystem;

struct Rig {
  camera::DeviceGeometry g = camera::default_device_geometry();
  std::unique_ptr<VirtualLeds> leds;
  std::unique_ptr<camera::VirtualBenchCamera> cam;
  explicit Rig(std::uint64_t seed = 1) {
    camera::VirtualScene scene;
    scene.observed_reflectance = std::vector<double>(5, 0.3);
    for (int b = 0; b < 5; ++b) scene.profile.push_back([](double r) { return 0.05 * std::exp(-2 * r) / r; });
    camera::VirtualCameraOptions o;
    o.white_rate_dn_per_s = std::vector<double>(5, 2e5);
    o.led_drift = std::vector<double>(5, 1.0);
    o.seed = seed;
    cam = std::make_unique<camera::VirtualBenchCamera>(g, scene, o,
                                                       [this](std::int64_t t) { return leds->state_at(t); });
    leds = std::make_unique<VirtualLeds>([this] { return cam->now_ns(); }, "VBENCH-0001");
  }
  SessionInfo info() const {
    SessionInfo i;
    i.plan = standard_plan(2, {1000, 4000}, {4000, 16000});
    i.geometry = g;
    i.device = leds->describe();
    return i;
  }
};

using appfab::testing::TempDir;

TEST(CapturePlan, StandardPlanAndJsonRoundTrip) {
  const CapturePlan p = standard_plan(5, {1000, 4000}, {4000, 16000, 64000});
  EXPECT_EQ(p.steps.size(), 11u);
  EXPECT_EQ(p.steps.back().name, "dark");
  EXPECT_EQ(p.steps.back().exposures_us, (std::vector<double>{1000, 4000, 16000, 64000}));
  EXPECT_EQ(p.frame_count(), 5u * 2 + 5u * 3 + 4);
  const CapturePlan back = plan_from_json(to_json(p), "p.json");
  EXPECT_EQ(back.hash(), p.hash());
  auto j = to_json(p);
  j["steps"][3]["exposures_us"][0] = nullptr;
  EXPECT_THROW(plan_from_json(j, "p.json"), Error);
  j = to_json(p);
  j["steps"][1]["name"] = "reflectance_b0";
  try {
    plan_from_json(j, "p.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("used twice"), std::string::npos);
  }
}

TEST(Session, FramesRoundTripBitExactAndReplay) {
  TempDir tmp("appfab_session");
  Rig rig;
  {
    Session s = Session::create(tmp / "s", rig.info());
    const CaptureSummary sum = run_capture(s, *rig.cam, *rig.leds);
    EXPECT_TRUE(sum.complete);
    EXPECT_EQ(sum.frames_captured, 2u * 2 + 2u * 2 + 3);
  }
  const Session s = Session::open(tmp / "s");
  EXPECT_TRUE(s.complete());
  EXPECT_FALSE(s.interrupted());
  EXPECT_EQ(s.frame_count(), 11u);
  // Re-render the first profile frame: same seed, same sequence number -> same pixels.
  const camera::Frame f = s.read_frame("profile_b1", 1);
  EXPECT_EQ(f.exposure_us, 16000);
  EXPECT_EQ(s.record("profile_b1", 1).led.set, camera::LedState::Set::kProfile);
  EXPECT_EQ(s.record("profile_b1", 1).led.channel, 1);
  Rig again;
  camera::LedState led{camera::LedState::Set::kProfile, 1, 1.0};
  again.leds->set_led(led);
  for (std::uint64_t i = 0; i < f.sequence; ++i) (void)camera::grab(*again.cam, 1);
  again.leds->set_led(led);
  EXPECT_EQ(camera::grab(*again.cam, 16000).pixels.data, f.pixels.data);
  // Events: LED changes and frames, in order.
  const auto ev = s.events();
  ASSERT_FALSE(ev.empty());
  EXPECT_EQ(ev.front()["type"], "led");
  EXPECT_EQ(ev.back()["set"], "off");
  // Replay delivers the recorded frames in plan order and refuses a wrong exposure.
  ReplayCamera replay(tmp / "s");
  EXPECT_EQ(replay.serial(), "VBENCH-0001");
  EXPECT_EQ(camera::grab(replay, 1000).pixels.data, s.read_frame("reflectance_b0", 0).pixels.data);
  EXPECT_THROW(camera::grab(replay, 1000), Error);  // next is 4000 µs
  EXPECT_THROW(Session::create(tmp / "s", rig.info()), Error);
}

TEST(Session, InterruptedSessionIsDetectedCleanedAndResumed) {
  TempDir tmp("appfab_session");
  {
    Rig rig;
    Session s = Session::create(tmp / "s", rig.info());
    CaptureOptions o;
    o.stop_after_frames = true;
    o.max_frames = 5;
    const CaptureSummary sum = run_capture(s, *rig.cam, *rig.leds, o);
    EXPECT_FALSE(sum.complete);
    EXPECT_EQ(sum.frames_captured, 5u);
  }
  // What a kill -9 leaves: a stale lock of a dead process, a temporary, a torn event line, and a
  // frame whose PNG was cut short.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  write_file_atomic(tmp / "s/lock", std::to_string(child) + "\n");
  write_file_atomic(tmp / "s/frames/profile_b0-1.png.tmp.99999", "partial");
  {
    std::ofstream ev(tmp / "s/events.jsonl", std::ios::app);
    ev << "{\"type\": \"fra";
  }
  fs::resize_file(tmp / "s/frames/reflectance_b1-1.png", 100);
  {
    const Session s = Session::open(tmp / "s");
    EXPECT_TRUE(s.interrupted());
    EXPECT_FALSE(s.complete());
    EXPECT_EQ(s.frame_count(), 4u);  // the truncated one is not counted
    EXPECT_FALSE(s.has_frame("reflectance_b1", 1));
    EXPECT_GE(s.recovery_notes().size(), 2u);
    EXPECT_NO_THROW(s.events());  // the torn last line is ignored
    EXPECT_THROW(s.read_frame("reflectance_b1", 1), Error);
  }
  Rig rig(2);
  Session s = Session::resume(tmp / "s");
  EXPECT_TRUE(s.interrupted());
  EXPECT_FALSE(fs::exists(tmp / "s/frames/profile_b0-1.png.tmp.99999"));
  const CaptureSummary sum = run_capture(s, *rig.cam, *rig.leds);
  EXPECT_TRUE(sum.complete);
  EXPECT_EQ(sum.frames_skipped, 4u);
  EXPECT_EQ(sum.frames_captured, 7u);
  EXPECT_TRUE(Session::open(tmp / "s").complete());
  // resume() cut the torn line off, so the events appended after it do not leave it mid-file.
  EXPECT_NO_THROW(Session::open(tmp / "s").events());
  EXPECT_EQ(Session::open(tmp / "s").events().back()["type"], "led");
  EXPECT_THROW(Session::resume(tmp / "s"), Error);  // nothing left to resume
}

TEST(Session, LockHeldByALiveProcessRefusesASecondWriter) {
  TempDir tmp("appfab_session");
  Rig rig;
  Session s = Session::create(tmp / "s", rig.info());
  write_file_atomic(tmp / "s/lock", "1\n");  // pid 1 is always alive
  EXPECT_FALSE(Session::open(tmp / "s").interrupted());
  try {
    Session::resume(tmp / "s");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kDevice);
  }
  EXPECT_THROW(Session::open(tmp / "nonexistent"), Error);
}

// The readers' messages name the file and the field (appfab/io/json_fields.h); the plan and the
// geometry a session embeds are named by their path in session.json.
TEST(CapturePlan, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const TempDir tmp("capture_plan_reader");
  testing::expect_reader_errors({tmp / "plan.json", to_json(standard_plan(2, {1000, 4000}, {4000, 16000})),
                                 "appfab.capture_plan", 1, "/steps/2/led/channel", "/steps/1/exposures_us/0"},
                                [](const std::string& p) { read_plan(p); });
  auto j = to_json(standard_plan(2, {1000, 4000}, {4000, 16000}));
  j["steps"][0]["led"]["drive"] = 1.5;
  EXPECT_EQ(testing::error_of([&] { plan_from_json(j, "p.json"); }),
            "'p.json': steps[0].led.drive: must be in [0, 1]");
}

TEST(Session, ReaderNamesFileAndFieldOfAWrongFormatNewerVersionMissingFieldAndNaN) {
  const TempDir tmp("session_reader");
  Rig rig;
  { Session s = Session::create(tmp / "s", rig.info()); }
  const std::string manifest = tmp / "s/session.json";
  const nlohmann::json good = nlohmann::json::parse(read_file(manifest));
  const auto open = [](const std::string& p) { Session::open(fs::path(p).parent_path().string()); };
  testing::expect_reader_errors(
      {manifest, good, "appfab.session", 1, "/geometry/sensor/width_px", "/plan/steps/3/exposures_us/1"},
      open);
  auto j = good;
  j["plan"]["format"] = "appfab.program";
  testing::write_json(manifest, j);
  EXPECT_EQ(testing::error_of([&] { open(manifest); }),
            "'" + manifest + "': plan.format: 'appfab.program' is not 'appfab.capture_plan'");
  j = good;
  j["geometry"]["patches"][1]["reflectance"] = 0;
  testing::write_json(manifest, j);
  EXPECT_EQ(testing::error_of([&] { open(manifest); }),
            "'" + manifest + "': geometry.patches[1].reflectance: must be in (0, 1]");
}

}  // namespace
}  // namespace appfab::capture
