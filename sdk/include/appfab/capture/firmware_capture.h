// Capturing through the instrument's firmware: a program (appfab.program) runs on a device
// (appfab::Device: the sim firmware, QEMU, USB) and every EXPOSURE event it reports becomes a frame
// of the session, rendered or delivered for the LED state the firmware reports (spec §3.4).
//
// Contract
//   plan_from_program(p) is the capture plan a program amounts to: one session step per program
//   step, named "<set>_b<channel>" (set "reflectance" | "profile"), drive = level / max_level of the
//   12-bit LED driver, bracket = the step's exposures; plus a "dark" step with every distinct
//   exposure of the program (ascending), taken after the run with every LED off. Program steps that
//   give the same name twice are refused (Error(kInvalidArgument) naming the step).
//   program_from_plan(plan, timing) is its inverse for plans whose last step is "dark" (LED off) and
//   whose other steps light one LED each with integer-µs exposures: the firmware program with the
//   given timing (lead-in, warm-up, gaps; hardware trigger), validated against the instrument's limits
//   (Error(kInvalidArgument) naming the step). plan_from_program(program_from_plan(p)) has p's steps.
//
//   run_firmware_capture(session, camera, device, program, led_for_frame, options) uploads the
//   program (also written as DIR/program.json, an appfab.program), arms and starts it, and
//   handles each EXPOSURE event as it arrives: the event goes into the session's events.jsonl
//   ("type": "firmware_exposure", the keys of docs/protocol.md plus "session_step"),
//   led_for_frame receives the LED state the firmware reports for that exposure
//   (the event's set/channel at the step's drive, times the fraction of the trigger window
//   [trigger_start, trigger_end) the LED was on), and the camera is triggered for one frame, which
//   the session stores with the step's nominal LED state (the rendered drive is in the "frame"
//   event). Frames the session already holds are still taken (so a seeded virtual camera stays in
//   step and a resumed session equals an uninterrupted one) but not written again. After RUN_DONE
//   the device must report every LED off; then the dark frames are taken and the session is marked
//   complete. Progress: "capture" per frame.
//   Interruptions: when the device link fails (unplugged: Error(kDevice)), no notice arrives within
//   options.event_timeout plus the program's longest step (Error(kTimeout)), the run ends with a
//   fault status, events were lost (RUN_DONE counts more than arrived), or a write fails (disk
//   full: Error(kIo)), the error is rethrown with the same code and a message naming the session,
//   the step the program was in ("step 3 (profile_b0)"), how many frames are stored, and
//   "--resume"; the session stays
//   "capturing" with an "interruptions" record in its manifest (and an "interrupted" event) when
//   the disk still takes them, so Session::open reports it interrupted and it can be resumed.
//   describe_firmware_device gives the session's "device" block: uri, serial, board, firmware
//   version, link.
#pragma once

#include <chrono>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "appfab/camera/camera.h"
#include "appfab/capture/runner.h"
#include "appfab/capture/session.h"
#include "appfab/device/device.h"

namespace appfab::capture {

CapturePlan plan_from_program(const fw::Program& program, const std::string& source);

struct ProgramTiming {
  std::uint32_t id = 1;
  std::uint32_t lead_in_us = 2000;    // START to the first LED on
  std::uint32_t step_gap_us = 30000;  // LED off to the next LED on
  std::uint32_t warmup_us = 2000;     // LED on to the first exposure
  std::uint32_t gap_us = 500;         // between the exposures of a bracket
};

fw::Program program_from_plan(const CapturePlan& plan, const ProgramTiming& timing = {});

struct FirmwareCaptureOptions {
  std::chrono::milliseconds event_timeout{10000};  // longest wait for the next notice
  int frame_timeout_ms = 10000;
  void validate() const;
};

nlohmann::json describe_firmware_device(const device::Device& device, const std::string& uri,
                                        const std::string& serial);

CaptureSummary run_firmware_capture(Session& session, camera::Camera& camera, device::Device& device,
                                    const fw::Program& program,
                                    const std::function<void(const camera::LedState&)>& led_for_frame,
                                    const FirmwareCaptureOptions& options = {});

}  // namespace appfab::capture
