// Programs: validation, wire encoding and the edge list (see include/appfab_fw/program.h).
#include "appfab_fw/program.h"

namespace appfab::fw {
namespace {

uint32_t detail_of(size_t step, size_t exposure = 0) {
  return static_cast<uint32_t>(step) | (static_cast<uint32_t>(exposure) << 8);
}

uint64_t total_us(const Program& p) {
  uint64_t t = p.lead_in_us;
  for (uint8_t i = 0; i < p.n_steps; ++i) {
    t += step_on_us(p.steps[i]);
    if (i + 1 < p.n_steps) t += p.step_gap_us;
  }
  return t;
}

}  // namespace

uint64_t step_on_us(const Step& s) {
  uint64_t t = s.warmup_us;
  for (uint8_t k = 0; k < s.n_exposures; ++k) t += s.exposure_us[k];
  if (s.n_exposures > 1) t += static_cast<uint64_t>(s.gap_us) * (s.n_exposures - 1);
  return t;
}

Verdict validate(const Program& p, const Limits& lim) {
  if (p.n_steps == 0) return {Status::kEmptyProgram, 0};
  if (p.n_steps > kMaxSteps) return {Status::kTooManySteps, p.n_steps};
  for (uint8_t i = 0; i < p.n_steps; ++i) {
    const Step& s = p.steps[i];
    if (s.set >= kLedSets) return {Status::kUnknownSet, detail_of(i)};
    if (s.channel >= kChannelsPerSet) return {Status::kUnknownChannel, detail_of(i)};
    if (s.level == 0 || s.level > lim.max_level) return {Status::kLevelOutOfRange, detail_of(i)};
    if (s.trigger_mode > static_cast<uint8_t>(TriggerMode::kFrameWindow))
      return {Status::kBadTriggerMode, detail_of(i)};
    if (s.n_exposures == 0) return {Status::kNoExposures, detail_of(i)};
    if (s.n_exposures > kMaxExposures) return {Status::kTooManyExposures, detail_of(i, s.n_exposures)};
    for (uint8_t k = 0; k < s.n_exposures; ++k) {
      if (s.exposure_us[k] < lim.min_exposure_us || s.exposure_us[k] > lim.max_exposure_us)
        return {Status::kExposureOutOfRange, detail_of(i, k)};
    }
    if (s.warmup_us > lim.max_warmup_us) return {Status::kWarmupOutOfRange, detail_of(i)};
    if (s.gap_us > lim.max_gap_us) return {Status::kGapOutOfRange, detail_of(i)};
    if (step_on_us(s) > lim.max_led_on_us) return {Status::kLedOnTooLong, detail_of(i)};
  }
  if (p.step_gap_us > lim.max_gap_us) return {Status::kGapOutOfRange, 0xFF};
  if (p.lead_in_us > lim.max_gap_us) return {Status::kGapOutOfRange, 0xFE};
  const uint64_t total = total_us(p);
  if (total > lim.max_duration_us) {
    const uint64_t ms = total / 1000;
    return {Status::kDurationTooLong, ms > 0xFFFFFFFFull ? 0xFFFFFFFFu : static_cast<uint32_t>(ms)};
  }
  // Duty cycle: on / (on + off until the same LED is next switched on) <= max_duty_permille / 1000.
  for (uint8_t i = 0; i < p.n_steps; ++i) {
    const Step& s = p.steps[i];
    const uint64_t on = step_on_us(s);
    uint64_t off = p.step_gap_us;
    bool reused = false;
    for (uint8_t j = static_cast<uint8_t>(i + 1); j < p.n_steps; ++j) {
      const Step& o = p.steps[j];
      if (o.set == s.set && o.channel == s.channel) {
        reused = true;
        break;
      }
      off += step_on_us(o) + p.step_gap_us;
    }
    if (reused && on * 1000 > static_cast<uint64_t>(lim.max_duty_permille) * (on + off))
      return {Status::kDutyCycleExceeded, detail_of(i)};
  }
  return {};
}

size_t encode_program(const Program& p, uint8_t* out, size_t cap) {
  Writer w(out, cap);
  w.u32(p.id);
  w.u32(p.lead_in_us);
  w.u32(p.step_gap_us);
  w.u8(p.n_steps);
  const uint8_t n = p.n_steps > kMaxSteps ? kMaxSteps : p.n_steps;
  for (uint8_t i = 0; i < n; ++i) {
    const Step& s = p.steps[i];
    w.u8(s.set);
    w.u8(s.channel);
    w.u16(s.level);
    w.u32(s.warmup_us);
    w.u32(s.gap_us);
    w.u8(s.trigger_mode);
    w.u8(s.n_exposures);
    const uint8_t m = s.n_exposures > kMaxExposures ? kMaxExposures : s.n_exposures;
    for (uint8_t k = 0; k < m; ++k) w.u32(s.exposure_us[k]);
  }
  return w.ok() ? w.size() : 0;
}

Verdict decode_program(const uint8_t* in, size_t n, Program* p) {
  Reader r(in, n);
  *p = Program{};
  p->id = r.u32();
  p->lead_in_us = r.u32();
  p->step_gap_us = r.u32();
  const uint8_t steps = r.u8();
  if (!r.ok()) return {Status::kBadPayload, static_cast<uint32_t>(n)};
  if (steps > kMaxSteps) return {Status::kTooManySteps, steps};
  p->n_steps = steps;
  for (uint8_t i = 0; i < steps; ++i) {
    Step& s = p->steps[i];
    s.set = r.u8();
    s.channel = r.u8();
    s.level = r.u16();
    s.warmup_us = r.u32();
    s.gap_us = r.u32();
    s.trigger_mode = r.u8();
    s.n_exposures = r.u8();
    if (!r.ok()) return {Status::kBadPayload, static_cast<uint32_t>(n)};
    if (s.n_exposures > kMaxExposures) return {Status::kTooManyExposures, detail_of(i, s.n_exposures)};
    for (uint8_t k = 0; k < s.n_exposures; ++k) s.exposure_us[k] = r.u32();
  }
  if (!r.done()) return {Status::kBadPayload, static_cast<uint32_t>(n)};
  return {};
}

uint32_t program_hash(const Program& p) {
  uint8_t buf[kMaxPayload];
  const size_t n = encode_program(p, buf, sizeof buf);
  return crc32(buf, n);
}

const char* edge_kind_name(EdgeKind k) {
  switch (k) {
    case EdgeKind::kLedOff: return "led_off";
    case EdgeKind::kTriggerEnd: return "trigger_end";
    case EdgeKind::kWindowEnd: return "window_end";
    case EdgeKind::kLedOn: return "led_on";
    case EdgeKind::kTriggerStart: return "trigger_start";
    case EdgeKind::kWindowStart: return "window_start";
  }
  return "unknown";
}

size_t max_edges(const Program& p) {
  size_t n = 0;
  for (uint8_t i = 0; i < p.n_steps && i < kMaxSteps; ++i)
    n += 2 + 2 * static_cast<size_t>(p.steps[i].n_exposures);
  return n;
}

size_t compute_edges(const Program& p, const Limits& lim, Edge* edges, size_t cap, uint64_t* duration_ticks) {
  const size_t need = max_edges(p);
  if (need > cap) return 0;
  const uint64_t tpu = lim.ticks_per_us;
  size_t n = 0;
  uint64_t t = static_cast<uint64_t>(p.lead_in_us) * tpu;
  for (uint8_t i = 0; i < p.n_steps; ++i) {
    const Step& s = p.steps[i];
    const bool window = s.trigger_mode == static_cast<uint8_t>(TriggerMode::kFrameWindow);
    const uint8_t open = static_cast<uint8_t>(window ? EdgeKind::kWindowStart : EdgeKind::kTriggerStart);
    const uint8_t close = static_cast<uint8_t>(window ? EdgeKind::kWindowEnd : EdgeKind::kTriggerEnd);
    edges[n++] = Edge{t, static_cast<uint8_t>(EdgeKind::kLedOn), s.set, s.channel, i, 0, s.level};
    uint64_t x = t + static_cast<uint64_t>(s.warmup_us) * tpu;
    for (uint8_t k = 0; k < s.n_exposures; ++k) {
      if (k > 0) x += static_cast<uint64_t>(s.gap_us) * tpu;
      edges[n++] = Edge{x, open, s.set, s.channel, i, k, 0};
      x += static_cast<uint64_t>(s.exposure_us[k]) * tpu;
      edges[n++] = Edge{x, close, s.set, s.channel, i, k, 0};
    }
    edges[n++] = Edge{x, static_cast<uint8_t>(EdgeKind::kLedOff), s.set, s.channel, i, 0, 0};
    t = x + static_cast<uint64_t>(p.step_gap_us) * tpu;
  }
  // Stable insertion sort by (tick, kind): the list is generated almost sorted, so this is linear
  // apart from the LED-off / last-exposure-end swap at the end of each step.
  for (size_t a = 1; a < n; ++a) {
    const Edge e = edges[a];
    size_t b = a;
    while (b > 0 &&
           (edges[b - 1].tick > e.tick || (edges[b - 1].tick == e.tick && edges[b - 1].kind > e.kind))) {
      edges[b] = edges[b - 1];
      --b;
    }
    edges[b] = e;
  }
  *duration_ticks = n ? edges[n - 1].tick : 0;
  return n;
}

}  // namespace appfab::fw
