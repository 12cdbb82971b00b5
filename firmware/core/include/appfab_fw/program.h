// Measurement programs and their edge list (spec §3.4: for each band of each LED set, switch the LED
// on, let it warm up, take an exposure bracket for HDR, switch it off).
//
// Contract
//   A Program is an ordered list of Steps. Each step names an LED set (0 = reflectance, 45° fibres,
//   for ρ̄; 1 = profile, contact fibres, for R̄_d) and channel 0..4, a drive level 0..max_level, a
//   warm-up time, an exposure bracket (1..kMaxExposures exposure times in µs), the gap between
//   exposures and the trigger mode (hardware trigger pulse, or a frame-window notice for
//   software-triggered cameras). Times are µs on the host and in the wire format; the device turns
//   them into timer ticks (Limits::ticks_per_us) before any arithmetic, so no rounding happens.
//
//   Timing model (ticks relative to the START tick; docs/protocol.md "Timing model"):
//     step 0 begins at lead_in; step i+1 begins at the LED-off tick of step i plus step_gap.
//     LED on at the step begin b; exposure k opens at b + warmup + Σ_{j<k}(e_j + gap) and closes
//     e_k later; the LED goes off when the last exposure closes.
//   Equal ticks have one order (EdgeKind's numeric value): LED off, trigger end, window end,
//   LED on, trigger start, window start — so an LED is off before the trigger is released, two
//   LEDs are never on together, and an exposure never opens before its LED is lit.
//
//   validate() checks a program against Limits and returns the first violation as
//   {Status, detail} (detail = step | exposure << 8 unless protocol.h says otherwise).
//   Duty cycle rule: for each step, on / (on + off_after) <= max_duty_permille / 1000, where
//   off_after is the time until the same LED is switched on again (a last use is unconstrained).
//   compute_edges() needs a valid program; it never allocates and writes at most
//   max_edges(program) edges.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "appfab_fw/protocol.h"

namespace appfab::fw {

constexpr uint8_t kLedSets = 2;
constexpr uint8_t kChannelsPerSet = 5;
constexpr uint8_t kMaxSteps = 32;
constexpr uint8_t kMaxExposures = 8;
constexpr size_t kMaxEdges = static_cast<size_t>(kMaxSteps) * (2 + 2 * kMaxExposures);

enum class TriggerMode : uint8_t { kHardware = 0, kFrameWindow = 1 };

struct Step {
  uint8_t set = 0;
  uint8_t channel = 0;
  uint16_t level = 0;
  uint32_t warmup_us = 0;
  uint32_t gap_us = 0;
  uint8_t trigger_mode = 0;  // TriggerMode
  uint8_t n_exposures = 0;
  uint32_t exposure_us[kMaxExposures] = {};
};

struct Program {
  uint32_t id = 0;           // chosen by the host; echoed in events
  uint32_t lead_in_us = 0;   // START to the first LED on
  uint32_t step_gap_us = 0;  // LED off of one step to LED on of the next
  uint8_t n_steps = 0;
  Step steps[kMaxSteps];
};

// Device limits. The defaults are the instrument's (docs/protocol.md "Limits").
struct Limits {
  uint32_t ticks_per_us = 1;
  uint32_t min_exposure_us = 10;
  uint32_t max_exposure_us = 10'000'000;
  uint32_t max_warmup_us = 10'000'000;
  uint32_t max_gap_us = 10'000'000;
  uint16_t max_level = 4095;  // 12-bit LED driver
  uint64_t max_led_on_us = 30'000'000;
  uint32_t max_duty_permille = 500;
  uint64_t max_duration_us = 1'200'000'000ull;  // 20 minutes
};

struct Verdict {
  Status status = Status::kOk;
  uint32_t detail = 0;
  bool ok() const { return status == Status::kOk; }
};

Verdict validate(const Program& p, const Limits& limits);

// LED on-time of one step in µs: its warm-up, every exposure and the gaps between them (what
// Limits::max_led_on_us bounds; the step's events are sent when it ends).
uint64_t step_on_us(const Step& s);

// Wire encoding of a program (the UPLOAD_PROGRAM payload, docs/protocol.md).
// encode returns bytes written or 0 when the buffer is too small.
size_t encode_program(const Program& p, uint8_t* out, size_t cap);
// Decodes; reports kTooManySteps / kTooManyExposures / kBadPayload with details.
Verdict decode_program(const uint8_t* in, size_t n, Program* p);
// CRC-32 of the wire encoding: the program hash reported by the device.
uint32_t program_hash(const Program& p);

enum class EdgeKind : uint8_t {
  kLedOff = 0,
  kTriggerEnd = 1,
  kWindowEnd = 2,
  kLedOn = 3,
  kTriggerStart = 4,
  kWindowStart = 5,
};
const char* edge_kind_name(EdgeKind k);

struct Edge {
  uint64_t tick = 0;  // relative to the START tick
  uint8_t kind = 0;   // EdgeKind
  uint8_t set = 0;
  uint8_t channel = 0;
  uint8_t step = 0;
  uint8_t exposure = 0;  // exposure index for trigger/window edges, 0 for LED edges
  uint16_t level = 0;    // LED level for kLedOn, 0 otherwise
};

size_t max_edges(const Program& p);
// Fills edges (sorted by tick, then EdgeKind) and the total duration in ticks (the last edge).
// Returns the number of edges, 0 if cap is too small.
size_t compute_edges(const Program& p, const Limits& limits, Edge* edges, size_t cap,
                     uint64_t* duration_ticks);

}  // namespace appfab::fw
