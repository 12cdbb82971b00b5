#include "appfab/capture/firmware_capture.h"

#include <algorithm>
#include <cmath>

#include "appfab/core/error.h"
#include "appfab/core/progress.h"
#include "appfab/device/program_json.h"
#include "appfab/io/atomic_file.h"

namespace appfab::capture {
namespace {

camera::LedState::Set set_of(std::uint8_t fw_set) {
  return fw_set == 0 ? camera::LedState::Set::kReflectance : camera::LedState::Set::kProfile;
}

std::string step_name(std::uint8_t fw_set, std::uint8_t channel) {
  return std::string(camera::led_set_name(set_of(fw_set))) + "_b" + std::to_string(channel);
}

}  // namespace

CapturePlan plan_from_program(const fw::Program& p, const std::string& source) {
  CapturePlan plan;
  plan.name = "firmware program " + std::to_string(p.id) + " (" + source + ")";
  std::vector<double> all;
  for (int s = 0; s < p.n_steps; ++s) {
    const fw::Step& st = p.steps[s];
    CaptureStep cs;
    cs.led.set = set_of(st.set);
    cs.led.channel = st.channel;
    cs.led.drive = static_cast<double>(st.level) / fw::Limits{}.max_level;
    cs.name = step_name(st.set, st.channel);
    for (const auto& earlier : plan.steps) {
      if (earlier.name == cs.name)
        throw Error(ErrorCode::kInvalidArgument, "program '" + source + "': steps[" + std::to_string(s) +
                                                     "] lights " + cs.name +
                                                     " a second time; a session step holds one bracket");
    }
    for (int k = 0; k < st.n_exposures; ++k) {
      cs.exposures_us.push_back(st.exposure_us[k]);
      if (std::find(all.begin(), all.end(), double(st.exposure_us[k])) == all.end())
        all.push_back(st.exposure_us[k]);
    }
    plan.steps.push_back(cs);
  }
  std::sort(all.begin(), all.end());
  plan.steps.push_back({"dark", camera::LedState{}, all});
  plan.validate("program '" + source + "'");
  return plan;
}

fw::Program program_from_plan(const CapturePlan& plan, const ProgramTiming& t) {
  plan.validate();
  const std::string where = "capture plan '" + plan.name + "'";
  if (plan.steps.back().name != "dark" || plan.steps.back().led.set != camera::LedState::Set::kOff)
    throw Error(ErrorCode::kInvalidArgument, where + ": the last step must be \"dark\" with every LED off");
  if (plan.steps.size() - 1 > fw::kMaxSteps)
    throw Error(ErrorCode::kInvalidArgument, where + ": " + std::to_string(plan.steps.size() - 1) +
                                                 " lit steps, the firmware runs at most " +
                                                 std::to_string(fw::kMaxSteps));
  fw::Program p;
  p.id = t.id;
  p.lead_in_us = t.lead_in_us;
  p.step_gap_us = t.step_gap_us;
  p.n_steps = static_cast<std::uint8_t>(plan.steps.size() - 1);
  for (std::size_t i = 0; i + 1 < plan.steps.size(); ++i) {
    const CaptureStep& cs = plan.steps[i];
    const std::string pre = where + ": steps[" + std::to_string(i) + "] (" + cs.name + ")";
    if (cs.led.set == camera::LedState::Set::kOff)
      throw Error(ErrorCode::kInvalidArgument, pre + ": only the final dark step may leave the LEDs off");
    if (cs.exposures_us.size() > fw::kMaxExposures)
      throw Error(ErrorCode::kInvalidArgument,
                  pre + ": more than " + std::to_string(fw::kMaxExposures) + " exposures");
    fw::Step& s = p.steps[i];
    s.set = cs.led.set == camera::LedState::Set::kReflectance ? 0 : 1;
    s.channel = static_cast<std::uint8_t>(cs.led.channel);
    s.level = static_cast<std::uint16_t>(std::lround(cs.led.drive * fw::Limits{}.max_level));
    s.warmup_us = t.warmup_us;
    s.gap_us = t.gap_us;
    s.trigger_mode = static_cast<std::uint8_t>(fw::TriggerMode::kHardware);
    s.n_exposures = static_cast<std::uint8_t>(cs.exposures_us.size());
    for (std::size_t k = 0; k < cs.exposures_us.size(); ++k) {
      const double e = cs.exposures_us[k];
      if (e != std::floor(e) || e > 4e9)
        throw Error(ErrorCode::kInvalidArgument,
                    pre + ": exposure " + std::to_string(e) + " us is not a whole number of microseconds");
      s.exposure_us[k] = static_cast<std::uint32_t>(e);
    }
  }
  const fw::Verdict v = fw::validate(p, fw::Limits{});
  if (!v.ok()) throw Error(ErrorCode::kInvalidArgument, where + ": " + device::describe_verdict(p, v));
  return p;
}

void FirmwareCaptureOptions::validate() const {
  require(event_timeout.count() > 0, "FirmwareCaptureOptions.event_timeout (ms)",
          static_cast<double>(event_timeout.count()), "must be > 0");
  require(frame_timeout_ms > 0, "FirmwareCaptureOptions.frame_timeout_ms", frame_timeout_ms, "must be > 0");
}

nlohmann::json describe_firmware_device(const device::Device& dev, const std::string& uri,
                                        const std::string& serial) {
  const auto& i = dev.info();
  return {{"uri", uri},
          {"serial", serial},
          {"board", i.board},
          {"firmware_version", i.firmware_version},
          {"link", i.link}};
}

CaptureSummary run_firmware_capture(Session& session, camera::Camera& cam, device::Device& dev,
                                    const fw::Program& program,
                                    const std::function<void(const camera::LedState&)>& led_for_frame,
                                    const FirmwareCaptureOptions& options) {
  options.validate();
  require(static_cast<bool>(led_for_frame), "run_firmware_capture: no LED state sink");
  const CapturePlan plan = session.plan();
  const camera::DeviceGeometry g = session.geometry();
  require(plan.steps.size() == static_cast<std::size_t>(program.n_steps) + 1,
          "run_firmware_capture: the session's plan does not have one step per program step plus \"dark\"");
  const std::string link = dev.info().link;
  // A step's events come when its LED goes off: wait the longest step (in real time, as on a real
  // instrument; a faster sim only comes sooner) plus the gap before it, on top of event_timeout.
  std::uint64_t longest_us = 0;
  for (int i = 0; i < program.n_steps; ++i) {
    const std::uint64_t us =
        (i == 0 ? program.lead_in_us : program.step_gap_us) + fw::step_on_us(program.steps[i]);
    longest_us = std::max(longest_us, us);
  }
  const std::chrono::milliseconds notice_wait =
      options.event_timeout + std::chrono::milliseconds(static_cast<std::int64_t>(longest_us / 1000));
  CaptureSummary summary;
  Progress progress("capture", plan.frame_count());
  // Where the program is: the step of the next event (events of a step arrive when its LED goes off).
  int running_step = 0;
  std::size_t events_seen = 0;
  auto where = [&] {
    if (running_step >= program.n_steps) return std::string("after the run");
    return "in step " + std::to_string(running_step) + " (" + plan.steps.at(running_step).name + ")";
  };
  // One frame for `step`/`k` (taken even when stored, see the header), written when missing.
  auto take = [&](const CaptureStep& cs, int k, double exposure_us, nlohmann::json frame_event) {
    camera::Frame f = camera::grab(cam, exposure_us, options.frame_timeout_ms);
    camera::validate_frame(f, g.width_px, g.height_px, "frame " + cs.name + "-" + std::to_string(k));
    if (session.has_frame(cs.name, k)) {
      ++summary.frames_skipped;
    } else {
      session.write_frame(cs.name, k, f, cs.led);
      frame_event.update({{"type", "frame"},
                          {"step", cs.name},
                          {"index", k},
                          {"exposure_us", f.exposure_us},
                          {"timestamp_ns", f.timestamp_ns},
                          {"sequence", f.sequence}});
      session.append_event(frame_event);
      ++summary.frames_captured;
    }
    progress.advance();
  };
  try {
    write_file_atomic(session.dir() + "/program.json", device::program_to_json(program).dump(2) + "\n");
    const auto up = dev.upload(program);
    dev.arm();
    const std::uint64_t start_tick = dev.start();
    session.append_event({{"type", "firmware_start"},
                          {"program_id", program.id},
                          {"hash", up.hash},
                          {"start_tick", start_tick},
                          {"ticks_per_us", dev.info().ticks_per_us}});
    cam.set_trigger_mode(camera::TriggerMode::kSoftware);
    cam.set_gain(plan.gain);
    cam.start();
    for (;;) {
      const auto e = dev.next_event(notice_wait);
      if (!e)
        throw Error(ErrorCode::kTimeout,
                    "device '" + link + "': no notice within " + std::to_string(notice_wait.count()) + " ms");
      if (e->kind == device::DeviceEvent::Kind::kRunDone) {
        if (e->done.status != static_cast<std::uint16_t>(fw::Status::kOk))
          throw Error(ErrorCode::kDevice, "device '" + link + "': run ended with status " +
                                              fw::status_name(static_cast<fw::Status>(e->done.status)) +
                                              " (" + std::to_string(e->done.status) + ")");
        if (e->done.events != events_seen)
          throw Error(ErrorCode::kDevice, "device '" + link + "': the firmware sent " +
                                              std::to_string(e->done.events) + " exposure events, " +
                                              std::to_string(events_seen) + " arrived");
        running_step = program.n_steps;
        break;
      }
      if (e->kind != device::DeviceEvent::Kind::kExposure) continue;
      const fw::EventRecord& ev = e->exposure;
      ++events_seen;
      if (ev.program_id != program.id || ev.step >= program.n_steps ||
          ev.exposure >= program.steps[ev.step].n_exposures)
        throw Error(ErrorCode::kProtocol,
                    "device '" + link + "': event for program " + std::to_string(ev.program_id) + " step " +
                        std::to_string(ev.step) + " exposure " + std::to_string(ev.exposure) +
                        " is not part of program " + std::to_string(program.id));
      running_step = ev.step;
      const fw::Step& st = program.steps[ev.step];
      const CaptureStep& cs = plan.steps.at(ev.step);
      nlohmann::json j = device::event_to_json(ev);
      j["type"] = "firmware_exposure";
      j["session_step"] = cs.name;
      session.append_event(j);
      const std::uint64_t window = ev.trigger_end_tick - ev.trigger_start_tick;
      if (window == 0)
        throw Error(ErrorCode::kProtocol, "device '" + link + "': event step " + std::to_string(ev.step) +
                                              " exposure " + std::to_string(ev.exposure) +
                                              " has an empty trigger window");
      const double on_fraction = static_cast<double>(device::LedTimeline::from_events({ev}).on_ticks(
                                     ev.set, ev.channel, ev.trigger_start_tick, ev.trigger_end_tick)) /
                                 static_cast<double>(window);
      camera::LedState lit{set_of(ev.set), ev.channel,
                           static_cast<double>(st.level) / fw::Limits{}.max_level * on_fraction};
      led_for_frame(lit);
      take(cs, ev.exposure, st.exposure_us[ev.exposure], {{"rendered_drive", lit.drive}});
      if (ev.exposure + 1 == st.n_exposures) running_step = ev.step + 1;
    }
    // Dark frames after the run: the firmware must report every LED off.
    const auto st = dev.status();
    if (st.led_mask != 0)
      throw Error(ErrorCode::kDevice, "device '" + link + "': LEDs still on after the run (mask " +
                                          std::to_string(st.led_mask) + ")");
    led_for_frame(camera::LedState{});
    const CaptureStep& dark = plan.steps.back();
    session.append_event(
        {{"type", "led"}, {"set", "off"}, {"channel", 0}, {"drive", 0.0}, {"led_mask", st.led_mask}});
    for (std::size_t k = 0; k < dark.exposures_us.size(); ++k)
      take(dark, static_cast<int>(k), dark.exposures_us[k], nlohmann::json::object());
    cam.stop();
    session.mark_complete();
  } catch (const Error& e) {
    rethrow_interrupted(session, e, where());
  }
  progress.finish();
  summary.complete = true;
  return summary;
}

}  // namespace appfab::capture
