#include "appfab/capture/runner.h"

#include "appfab/core/error.h"
#include "appfab/core/progress.h"

namespace appfab::capture {
VirtualLeds::VirtualLeds(std::function<std::int64_t()> now, std::string serial)
    : now_(std::move(now)), serial_(std::move(serial)) {
  require(static_cast<bool>(now_), "VirtualLeds: no clock");
}

void VirtualLeds::set_led(const camera::LedState& led) {
  require(led.drive >= 0 && led.drive <= 1, "LED drive", led.drive, "must be in [0, 1]");
  history_.emplace_back(now_(), led);
}

camera::LedState VirtualLeds::state_at(std::int64_t t_ns) const {
  camera::LedState s;
  for (const auto& [t, led] : history_) {
    if (t <= t_ns) s = led;
  }
  return s;
}

nlohmann::json VirtualLeds::describe() const {
  return {{"uri", "virtual"}, {"serial", serial_}, {"board", "virtual bench"}, {"firmware_version", "none"}};
}

void rethrow_interrupted(Session& session, const Error& e, const std::string& where) {
  const std::string msg = "capture into session '" + session.dir() + "' interrupted " + where + " with " +
                          std::to_string(session.frame_count()) + " of " +
                          std::to_string(session.plan().frame_count()) + " frames stored: " + e.what() +
                          " (the frames stored are kept; continue with --resume)";
  session.mark_interrupted(
      {{"reason", e.what()}, {"where", where}, {"code", std::string(error_code_name(e.code()))}});
  throw Error(e.code(), msg);
}

namespace {

// run_capture, with `where` telling the step in progress.
CaptureSummary run_capture_steps(Session& session, camera::Camera& camera, LightController& lights,
                                 const CaptureOptions& options, std::string& where) {
  const CapturePlan plan = session.plan();
  const camera::DeviceGeometry g = session.geometry();
  CaptureSummary summary;
  Progress progress("capture", plan.frame_count());
  camera.set_trigger_mode(camera::TriggerMode::kSoftware);
  camera.set_gain(plan.gain);
  camera.start();
  for (const auto& step : plan.steps) {
    bool all_there = true;
    for (std::size_t k = 0; k < step.exposures_us.size(); ++k)
      all_there &= session.has_frame(step.name, static_cast<int>(k));
    if (all_there) {
      summary.frames_skipped += step.exposures_us.size();
      progress.advance(step.exposures_us.size());
      continue;
    }
    where = "in step " + std::to_string(&step - plan.steps.data()) + " (" + step.name + ")";
    lights.set_led(step.led);
    session.append_event({{"type", "led"},
                          {"step", step.name},
                          {"set", camera::led_set_name(step.led.set)},
                          {"channel", step.led.channel},
                          {"drive", step.led.drive}});
    for (std::size_t k = 0; k < step.exposures_us.size(); ++k) {
      if (session.has_frame(step.name, static_cast<int>(k))) {
        ++summary.frames_skipped;
        progress.advance();
        continue;
      }
      if (options.stop_after_frames && summary.frames_captured >= options.max_frames) {
        camera.stop();
        return summary;
      }
      camera::Frame f = camera::grab(camera, step.exposures_us[k], options.timeout_ms);
      camera::validate_frame(f, g.width_px, g.height_px, "frame " + step.name + "-" + std::to_string(k));
      session.write_frame(step.name, static_cast<int>(k), f, step.led);
      session.append_event({{"type", "frame"},
                            {"step", step.name},
                            {"index", k},
                            {"exposure_us", f.exposure_us},
                            {"timestamp_ns", f.timestamp_ns},
                            {"sequence", f.sequence}});
      ++summary.frames_captured;
      progress.advance();
    }
  }
  where = "after the last step";
  lights.set_led(camera::LedState{});
  session.append_event({{"type", "led"}, {"set", "off"}, {"channel", 0}, {"drive", 0.0}});
  camera.stop();
  session.mark_complete();
  progress.finish();
  summary.complete = true;
  return summary;
}

}  // namespace

CaptureSummary run_capture(Session& session, camera::Camera& camera, LightController& lights,
                           const CaptureOptions& options) {
  std::string where = "before the first step";
  try {
    return run_capture_steps(session, camera, lights, options, where);
  } catch (const Error& e) {
    rethrow_interrupted(session, e, where);
  }
}

}  // namespace appfab::capture
