// The HIL scenarios (see scenarios.h). Each uses only the SDK's public Device API plus raw frames
// for the link-robustness checks.
#include "scenarios.h"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <thread>

#include "appfab/core/error.h"

namespace appfab::hil {
namespace {

using namespace std::chrono_literals;
using device::Device;
using device::DeviceEvent;

void check(bool ok, const std::string& what) {
  if (!ok) throw ScenarioFailure(what);
}
template <class A, class B>
void check_eq(const A& a, const B& b, const std::string& what) {
  if (!(a == b)) {
    std::ostringstream s;
    s << what << ": got " << +a << ", expected " << +b;
    throw ScenarioFailure(s.str());
  }
}

fw::Program hdr_program(uint32_t id = 100) {
  fw::Program p;
  p.id = id;
  p.lead_in_us = 1000;
  p.step_gap_us = 2000;
  p.n_steps = 4;
  for (uint8_t i = 0; i < p.n_steps; ++i) {
    fw::Step& s = p.steps[i];
    s.set = i % 2;
    s.channel = static_cast<uint8_t>(i);
    s.level = static_cast<uint16_t>(1000 + 100 * i);
    s.warmup_us = 2000;
    s.gap_us = 300;
    s.n_exposures = 4;
    for (uint8_t k = 0; k < 4; ++k) s.exposure_us[k] = 250u << (2 * k);  // 250 µs .. 16 ms
  }
  p.steps[3].trigger_mode = static_cast<uint8_t>(fw::TriggerMode::kFrameWindow);
  return p;
}

struct RunLog {
  uint64_t start_tick = 0;
  std::vector<fw::EventRecord> exposures;
  std::vector<fw::FrameWindow> windows;
  fw::RunDone done;
};

// Waits for RUN_DONE, sending heartbeats when `beat` > 0; `limit` bounds the wait in real time.
RunLog collect(Device& d, uint64_t start, std::chrono::milliseconds limit, std::chrono::milliseconds beat) {
  RunLog log;
  log.start_tick = start;
  const auto give_up = std::chrono::steady_clock::now() + limit;
  for (;;) {
    check(std::chrono::steady_clock::now() < give_up,
          "no RUN_DONE within " + std::to_string(limit.count()) + " ms");
    auto e = d.next_event(beat.count() > 0 ? beat : 200ms);
    if (beat.count() > 0) d.heartbeat();
    if (!e) continue;
    if (e->kind == DeviceEvent::Kind::kExposure) log.exposures.push_back(e->exposure);
    if (e->kind == DeviceEvent::Kind::kFrameWindow) log.windows.push_back(e->window);
    if (e->kind == DeviceEvent::Kind::kRunDone) {
      log.done = e->done;
      return log;
    }
  }
}

std::chrono::milliseconds real_ms(const Rig& rig, double speed, uint64_t device_us) {
  return std::chrono::milliseconds(static_cast<int64_t>(device_us / 1000.0 / rig.real_time_factor(speed)) +
                                   5000);
}

// Every exposure event equals its dry-run edges: LED on/off of its step, trigger (or window)
// start/end of its exposure, all START-relative.
void compare_with_dry_run(const RunLog& log, const device::DryRun& dry, const fw::Program& p) {
  size_t expected = 0;
  for (uint8_t i = 0; i < p.n_steps; ++i) expected += p.steps[i].n_exposures;
  check(log.done.status == 0,
        std::string("RUN_DONE status: ") + fw::status_name(static_cast<fw::Status>(log.done.status)));
  check_eq(log.exposures.size(), expected, "exposure events");
  check_eq(log.done.end_tick, log.start_tick + dry.duration_ticks, "RUN_DONE end tick");
  for (size_t n = 0; n < log.exposures.size(); ++n) {
    const auto& ev = log.exposures[n];
    const std::string at = "event " + std::to_string(n) + " (step " + std::to_string(ev.step) +
                           ", exposure " + std::to_string(ev.exposure) + ")";
    int seen = 0;
    for (const auto& e : dry.edges) {
      if (e.step != ev.step) continue;
      const uint64_t t = log.start_tick + e.tick;
      const auto k = static_cast<fw::EdgeKind>(e.kind);
      if (k == fw::EdgeKind::kLedOn) check_eq(ev.led_on_tick, t, at + " led_on"), ++seen;
      if (k == fw::EdgeKind::kLedOff) check_eq(ev.led_off_tick, t, at + " led_off"), ++seen;
      if (e.exposure != ev.exposure) continue;
      if (k == fw::EdgeKind::kTriggerStart || k == fw::EdgeKind::kWindowStart)
        check_eq(ev.trigger_start_tick, t, at + " trigger_start"), ++seen;
      if (k == fw::EdgeKind::kTriggerEnd || k == fw::EdgeKind::kWindowEnd)
        check_eq(ev.trigger_end_tick, t, at + " trigger_end"), ++seen;
    }
    check_eq(seen, 4, at + " matched edges");
    check_eq(ev.flags, 0, at + " flags");
  }
}

// ------------------------------------------------------------------------------------------------

void hello_version(Rig& rig) {
  Device d = rig.open();
  const auto& i = d.info();
  check_eq(i.protocol_version, fw::kProtocolVersion, "protocol_version");
  check(i.min_version <= fw::kProtocolVersion, "min_version <= protocol_version");
  check(!i.firmware_version.empty() && !i.board.empty(), "firmware version and board are reported");
  const auto again = d.hello();
  check_eq(again.boot_nonce, i.boot_nonce, "boot nonce is stable within a boot");
  // A host speaking a protocol older than the device accepts is refused with version_mismatch.
  try {
    d.request(static_cast<uint8_t>(fw::Msg::kHello), {0, 0}, "hello(v0)");
    throw ScenarioFailure("HELLO v0 was accepted");
  } catch (const Error& e) {
    check_eq(d.last_device_error().code, static_cast<uint16_t>(fw::Status::kVersionMismatch),
             "HELLO v0 error");
  }
  // An unknown message number gets unknown_message, and the device keeps answering.
  try {
    d.request(0x3C, {}, "message 0x3C");
    throw ScenarioFailure("unknown message 0x3C was accepted");
  } catch (const Error&) {
    check_eq(d.last_device_error().code, static_cast<uint16_t>(fw::Status::kUnknownMessage),
             "message 0x3C error");
  }
  d.ping();
}

void invalid_programs(Rig& rig) {
  Device d = rig.open();
  struct Case {
    const char* name;
    std::function<void(fw::Program&)> mutate;
    fw::Status expect;
  };
  const std::vector<Case> cases = {
      {"empty", [](fw::Program& p) { p.n_steps = 0; }, fw::Status::kEmptyProgram},
      {"unknown set", [](fw::Program& p) { p.steps[1].set = 2; }, fw::Status::kUnknownSet},
      {"unknown channel", [](fw::Program& p) { p.steps[2].channel = 5; }, fw::Status::kUnknownChannel},
      {"level", [](fw::Program& p) { p.steps[0].level = 60000; }, fw::Status::kLevelOutOfRange},
      {"trigger mode", [](fw::Program& p) { p.steps[0].trigger_mode = 9; }, fw::Status::kBadTriggerMode},
      {"no exposures", [](fw::Program& p) { p.steps[3].n_exposures = 0; }, fw::Status::kNoExposures},
      {"exposure too short", [](fw::Program& p) { p.steps[1].exposure_us[2] = 1; },
       fw::Status::kExposureOutOfRange},
      {"exposure too long", [](fw::Program& p) { p.steps[1].exposure_us[0] = 20'000'000; },
       fw::Status::kExposureOutOfRange},
      {"warm-up", [](fw::Program& p) { p.steps[0].warmup_us = 11'000'000; }, fw::Status::kWarmupOutOfRange},
      {"gap", [](fw::Program& p) { p.steps[0].gap_us = 11'000'000; }, fw::Status::kGapOutOfRange},
      {"LED on-time",
       [](fw::Program& p) {
         p.steps[0].n_exposures = 4;
         for (auto& e : p.steps[0].exposure_us) e = 8'000'000;
       },
       fw::Status::kLedOnTooLong},
      {"duty cycle",
       [](fw::Program& p) {
         p.steps[1] = p.steps[0];
         p.step_gap_us = 0;
       },
       fw::Status::kDutyCycleExceeded},
      {"total duration",
       [](fw::Program& p) {
         p.n_steps = 32;
         for (uint8_t i = 0; i < 32; ++i) {
           p.steps[i] = p.steps[0];
           p.steps[i].set = i % 2;
           p.steps[i].channel = static_cast<uint8_t>(i % 5);
           p.steps[i].n_exposures = 2;
           p.steps[i].exposure_us[0] = p.steps[i].exposure_us[1] = 10'000'000;
         }
         p.step_gap_us = 10'000'000;
         p.lead_in_us = 10'000'000;
         for (int k = 0; k < 32; ++k) p.steps[k].warmup_us = 9'500'000;  // 32 x 29.5 s + 32 x 10 s > 20 min
       },
       fw::Status::kDurationTooLong},
  };
  for (const auto& c : cases) {
    fw::Program p = hdr_program();
    c.mutate(p);
    try {
      d.upload(p);
      throw ScenarioFailure(std::string("invalid program '") + c.name + "' was accepted");
    } catch (const Error&) {
      check_eq(d.last_device_error().code, static_cast<uint16_t>(c.expect),
               std::string("error for '") + c.name + "'");
    }
  }
  // Too many steps / exposures cannot be built as a Program: send the wire bytes.
  std::vector<uint8_t> many_steps(13, 0);
  many_steps[12] = fw::kMaxSteps + 1;
  std::vector<uint8_t> many_exposures(13 + 14, 0);
  many_exposures[12] = 1;
  many_exposures[13 + 13] = fw::kMaxExposures + 1;
  for (const auto& [name, payload, expect] :
       {std::tuple{"too many steps", many_steps, fw::Status::kTooManySteps},
        std::tuple{"too many exposures", many_exposures, fw::Status::kTooManyExposures},
        std::tuple{"truncated payload", std::vector<uint8_t>(7, 1), fw::Status::kBadPayload}}) {
    try {
      d.request(static_cast<uint8_t>(fw::Msg::kUploadProgram), payload, name);
      throw ScenarioFailure(std::string(name) + " was accepted");
    } catch (const Error&) {
      check_eq(d.last_device_error().code, static_cast<uint16_t>(expect),
               std::string("error for '") + name + "'");
    }
  }
  // After all the rejections the device holds no program and still takes a valid one.
  check_eq(static_cast<int>(d.status().state), static_cast<int>(fw::State::kIdle), "state after rejections");
  d.upload(hdr_program());
  check_eq(static_cast<int>(d.status().state), static_cast<int>(fw::State::kLoaded),
           "state after a valid upload");
}

RunLog run_hdr(Rig& rig, device::DryRun* dry_out) {
  const double speed = 10;
  Device d = rig.open(speed);
  const fw::Program p = hdr_program();
  const auto up = d.upload(p);
  check_eq(up.hash, fw::program_hash(p), "program hash");
  const auto dry = d.dry_run();
  check_eq(dry.edges.size(), fw::max_edges(p), "dry-run edge count");
  d.arm();
  const uint64_t start = d.start();
  RunLog log = collect(d, start, real_ms(rig, speed, dry.duration_ticks / d.info().ticks_per_us), 0ms);
  compare_with_dry_run(log, dry, p);
  check_eq(log.windows.size(), 2u * p.steps[3].n_exposures, "frame-window notices");
  const auto st = d.status();
  check_eq(st.led_mask, 0, "LEDs after the run");
  check(!st.trigger, "trigger low after the run");
  if (dry_out) *dry_out = dry;
  return log;
}

void hdr_event_log(Rig& rig) {
  device::DryRun dry;
  const RunLog a = run_hdr(rig, &dry);
  if (!rig.deterministic()) return;
  // Bit-identical across two boots: every event tick relative to START is the same. (The START
  // tick itself depends on when the host's bytes arrived, which no emulator makes reproducible.)
  const RunLog b = run_hdr(rig, nullptr);
  check_eq(b.exposures.size(), a.exposures.size(), "second boot exposure count");
  for (size_t i = 0; i < a.exposures.size(); ++i) {
    const auto& x = a.exposures[i];
    const auto& y = b.exposures[i];
    check_eq(y.trigger_start_tick - b.start_tick, x.trigger_start_tick - a.start_tick,
             "second boot trigger start");
    check_eq(y.trigger_end_tick - b.start_tick, x.trigger_end_tick - a.start_tick, "second boot trigger end");
    check_eq(y.led_on_tick - b.start_tick, x.led_on_tick - a.start_tick, "second boot LED on");
    check_eq(y.led_off_tick - b.start_tick, x.led_off_tick - a.start_tick, "second boot LED off");
  }
}

void abort_mid_exposure(Rig& rig) {
  Device d = rig.open(1.0);
  fw::Program p = hdr_program();
  for (uint8_t i = 0; i < p.n_steps; ++i) p.steps[i].exposure_us[3] = 2'000'000;  // long last exposure
  d.upload(p);
  d.arm();
  d.start();
  // Poll until the device is inside an exposure with its LED lit.
  device::DeviceStatus st;
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  do {
    check(std::chrono::steady_clock::now() < give_up, "never saw an exposure in progress");
    std::this_thread::sleep_for(2ms);
    st = d.status();
  } while (!(st.trigger && st.led_mask != 0));
  const auto ab = d.abort();
  check(ab.leds_off_tick >= ab.abort_tick && ab.leds_off_tick - ab.abort_tick <= 1,
        "LEDs off within one tick of ABORT (abort " + std::to_string(ab.abort_tick) + ", off " +
            std::to_string(ab.leds_off_tick) + ")");
  st = d.status();
  check_eq(st.led_mask, 0, "LED mask after abort");
  check(!st.trigger, "trigger low after abort");
  check_eq(static_cast<int>(st.state), static_cast<int>(fw::State::kAborted), "state after abort");
  RunLog log = collect(d, 0, 5s, 0ms);
  check_eq(log.done.status, static_cast<uint16_t>(fw::Status::kAborted), "RUN_DONE status");
  check(!log.exposures.empty(), "the interrupted step reports its exposures");
  const auto& last = log.exposures.back();
  check(last.flags & fw::kEventAborted, "the interrupted exposure is flagged aborted");
  check(last.led_off_tick - ab.abort_tick <= 1, "the interrupted step's LED off tick is the abort tick");
}

void heartbeat_loss(Rig& rig) {
  const double speed = 1.0;
  Device d = rig.open(speed);
  // The watchdog runs from ARM on (protocol.md: no valid frame for heartbeat_timeout_us while armed
  // or running), so the timeout must outlast the host's ARM -> START round trips: with 50 ms the
  // USB gadget once faulted before START arrived in the virtual USB lab (TCG guest, host load
  // average 18-20; START refused: wrong_state, detail 6 = faulted). So 1 s of real time on the
  // rig's clock (sim, USB: 1 s; QEMU, whose bound is 0.05 device µs per µs: 50 ms, as before, so
  // that its guest need not emulate a whole second), and a program that lasts longer (2 s last
  // exposures: > 8 s), so that the loss comes mid-run.
  fw::Program p = hdr_program();
  for (uint8_t i = 0; i < p.n_steps; ++i) p.steps[i].exposure_us[3] = 2'000'000;
  d.upload(p);
  const auto hb_us = static_cast<uint64_t>(1e6 * std::clamp(rig.real_time_factor(speed), 0.05, 1.0));
  d.arm({std::chrono::microseconds(hb_us), std::chrono::microseconds(0)});
  const uint64_t start = d.start();
  // Stay silent (next_event only reads): the device must stop by itself within the timeout. The
  // wait is for RUN_DONE; its limit, twice the timeout in real time + 5 s, is a hang guard.
  RunLog log = collect(d, start, real_ms(rig, speed, 2 * hb_us), 0ms);
  check_eq(log.done.status, static_cast<uint16_t>(fw::Status::kHeartbeatLost), "RUN_DONE status");
  const uint64_t hb_ticks = hb_us * d.info().ticks_per_us;
  check(log.done.end_tick <= start + hb_ticks + d.info().ticks_per_us * 1000,
        "stopped within the heartbeat timeout (+1 ms) after the last frame");
  const auto st = d.status();
  check_eq(st.led_mask, 0, "LED mask after heartbeat loss");
  check_eq(static_cast<int>(st.state), static_cast<int>(fw::State::kFaulted), "state after heartbeat loss");
  const auto diag = d.diagnostics();
  check(diag.counters.heartbeat_losses >= 1, "heartbeat_losses counter");
  check(diag.n_faults >= 1 &&
            diag.faults[diag.n_faults - 1].code == static_cast<uint16_t>(fw::Status::kHeartbeatLost),
        "fault ring holds heartbeat_lost");
  d.clear_faults();
  check_eq(static_cast<int>(d.status().state), static_cast<int>(fw::State::kLoaded),
           "state after clear_faults");
}

void bad_frames(Rig& rig) {
  Device d = rig.open();
  const auto before = d.diagnostics().counters;
  // Garbage with a delimiter: a COBS or length error.
  d.send_raw({0x13, 0x37, 0xFF, 0x02, 0x00});
  // A truncated frame: the first half of a PING, then the delimiter.
  std::vector<uint8_t> wire(fw::kMaxEncodedFrame);
  const uint8_t nonce[4] = {1, 2, 3, 4};
  wire.resize(
      fw::encode_frame(static_cast<uint8_t>(fw::Msg::kPing), 999, nonce, 4, wire.data(), wire.size()));
  std::vector<uint8_t> half(wire.begin(), wire.begin() + 6);
  half.push_back(0);
  d.send_raw(half);
  // Bad CRC: flip a payload bit.
  std::vector<uint8_t> bad = wire;
  bad[8] ^= 0x04;
  d.send_raw(bad);
  d.send_raw(bad);
  // An overlong run without a delimiter.
  std::vector<uint8_t> flood(fw::kMaxEncodedFrame + 100, 0x41);
  flood.push_back(0);
  d.send_raw(flood);
  // The device still answers, and its counters saw it all.
  const auto pong = d.ping();
  check(pong.device_tick > 0, "ping after bad frames");
  const auto after = d.diagnostics().counters;
  check_eq(after.crc_errors - before.crc_errors, 2u, "crc_errors increment");
  check_eq(after.overflow_errors - before.overflow_errors, 1u, "overflow_errors increment");
  check_eq((after.cobs_errors + after.length_errors) - (before.cobs_errors + before.length_errors), 2u,
           "cobs/length error increment");
  check(after.frames_rx > before.frames_rx, "frames still received");
}

void long_program(Rig& rig) {
  // A 10-minute program in simulated time: 20 steps of 20 s each, 10 s between steps, 10 s lead-in.
  // Rigs whose guest time cannot outrun real time by much (QEMU) run the first `steps` steps.
  const uint8_t steps = static_cast<uint8_t>(rig.long_program_steps());
  fw::Program p;
  p.id = 600;
  p.lead_in_us = 10'000'000;
  p.step_gap_us = 10'000'000;
  p.n_steps = steps;
  for (uint8_t i = 0; i < steps; ++i) {
    fw::Step& s = p.steps[i];
    s.set = i % 2;
    s.channel = static_cast<uint8_t>((i / 2) % 5);
    s.level = 2000;
    s.warmup_us = 5'000'000;
    s.gap_us = 0;
    s.n_exposures = 3;
    s.exposure_us[0] = 1'000'000;
    s.exposure_us[1] = 4'000'000;
    s.exposure_us[2] = 10'000'000;
  }
  const uint64_t total_us = 10'000'000ull + steps * 20'000'000ull + (steps - 1) * 10'000'000ull;
  const double speed = 1000;
  Device d = rig.open(speed);
  d.upload(p);
  const auto dry = d.dry_run();
  check_eq(dry.duration_ticks, total_us * d.info().ticks_per_us, "program duration");
  d.calibrate_clock(4);
  const bool rate_known = rig.clock_rate_known();
  // Heartbeat supervision only where the host can keep pace with the guest.
  // 120 s of device time = 120 ms of host time at speed 1000: a loaded CI host may stall that long.
  const auto hb = std::chrono::microseconds(rate_known ? 120'000'000 : 0);
  d.arm({hb, std::chrono::microseconds(0)});
  const uint64_t start = d.start();
  const auto beat = rate_known ? std::chrono::milliseconds(std::max<int64_t>(
                                     1, static_cast<int64_t>(10000 / rig.real_time_factor(speed))))
                               : std::chrono::milliseconds(0);
  RunLog log = collect(d, start, real_ms(rig, speed, total_us), beat);
  // No drift: every edge of the whole run lands on its dry-run tick, the last one included.
  compare_with_dry_run(log, dry, p);
  // And the device clock runs at its nominal rate against the host's CLOCK_MONOTONIC.
  d.calibrate_clock(4);
  if (!rate_known) return;
  const double nominal = d.info().ticks_per_us / 1000.0 * rig.real_time_factor(speed);
  const double rate = d.clock().ticks_per_ns();
  check(std::abs(rate / nominal - 1) < 0.05,
        "device clock rate " + std::to_string(rate) + " ticks/ns vs nominal " + std::to_string(nominal));
}

}  // namespace

const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> s = {
      {"hello_version", "HELLO: versions, board, boot nonce; old host and unknown message refused",
       hello_version},
      {"invalid_programs", "every invalid-program class rejected with its specific error", invalid_programs},
      {"hdr_event_log", "multi-step HDR run: event log equals the dry-run edge list exactly", hdr_event_log},
      {"abort_mid_exposure", "ABORT mid-exposure: every LED off within one tick", abort_mid_exposure},
      {"heartbeat_loss", "host silent while running: the device aborts by itself", heartbeat_loss},
      {"bad_frames", "garbage, truncated, bad-CRC, overlong frames: counted, device keeps answering",
       bad_frames},
      {"long_program", "10-minute-equivalent program (simulated time) runs without drift", long_program},
  };
  return s;
}

}  // namespace appfab::hil
