// Running a capture plan: LEDs, camera and session together, resumable.
//
// Contract
//   run_capture(session, camera, lights, options) walks the session's plan step by step: sets the
//   LEDs (lights.set_led, logged as an event), then captures the step's bracket, writing each frame
//   into the session as it arrives (software trigger, or external trigger when the light
//   controller triggers the camera). Frames the session already holds are skipped, so the same
//   call resumes an interrupted session. At the end the LEDs are switched off and the session is
//   marked complete. A Progress line shows "capture <step>" per frame.
//   The frame size must match the session's device geometry (Error(kFormat) naming the frame).
//   Errors (camera unplugged → Error(kDevice) or kTimeout; disk full → Error(kIo)) are rethrown by
//   rethrow_interrupted: same code, a message naming the session, the step in progress, the frames
//   stored and --resume; the interruption is recorded (Session::mark_interrupted). What was written
//   stays valid and the session stays "capturing", i.e. resumable.
#pragma once

#include <functional>
#include <mutex>
#include <vector>

#include "appfab/core/error.h"

#include "appfab/camera/camera.h"
#include "appfab/capture/session.h"

namespace appfab::capture {

// What switches the LEDs: the firmware (appfab::Device) or, on the virtual bench, VirtualLeds.
class LightController {
 public:
  virtual ~LightController() = default;
  virtual void set_led(const camera::LedState& led) = 0;
  virtual nlohmann::json describe() const = 0;  // uri, serial, firmware version, board
  virtual std::string serial() const = 0;
};

// LEDs of the virtual bench: state changes take effect at the camera clock's time `now()`;
// state_at(t) answers the virtual camera's LED source.
class VirtualLeds : public LightController {
 public:
  VirtualLeds(std::function<std::int64_t()> now, std::string serial);
  void set_led(const camera::LedState& led) override;
  nlohmann::json describe() const override;
  std::string serial() const override { return serial_; }
  camera::LedState state_at(std::int64_t t_ns) const;

 private:
  std::function<std::int64_t()> now_;
  std::string serial_;
  std::vector<std::pair<std::int64_t, camera::LedState>> history_;
};

struct CaptureOptions {
  int timeout_ms = 10000;
  bool stop_after_frames = false;  // testing interrupted sessions: stop after max_frames new frames
  std::size_t max_frames = 0;
};

struct CaptureSummary {
  std::size_t frames_captured = 0, frames_skipped = 0;
  bool complete = false;
};

CaptureSummary run_capture(Session& session, camera::Camera& camera, LightController& lights,
                           const CaptureOptions& options = {});

// Records the interruption in `session` and throws Error(e.code()) naming the session, `where`
// ("in step 3 (profile_b0)"), the frames stored, e's message and --resume.
[[noreturn]] void rethrow_interrupted(Session& session, const Error& e, const std::string& where);

}  // namespace appfab::capture
