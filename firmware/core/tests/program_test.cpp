// Programs: every validation error class, the edge list against hand-computed ticks, the order of
// equal ticks, the wire format round trip.
#include "appfab_fw/program.h"

#include <gtest/gtest.h>

#include <vector>

namespace appfab::fw {
namespace {

Step step(uint8_t set, uint8_t ch, std::vector<uint32_t> exp_us, uint32_t warmup_us = 1000,
          uint32_t gap_us = 100) {
  Step s;
  s.set = set;
  s.channel = ch;
  s.level = 2000;
  s.warmup_us = warmup_us;
  s.gap_us = gap_us;
  s.n_exposures = static_cast<uint8_t>(exp_us.size());
  for (size_t k = 0; k < exp_us.size() && k < kMaxExposures; ++k) s.exposure_us[k] = exp_us[k];
  return s;
}

Program two_steps() {
  Program p;
  p.id = 7;
  p.lead_in_us = 500;
  p.step_gap_us = 2000;
  p.n_steps = 2;
  p.steps[0] = step(0, 1, {100, 400});
  p.steps[1] = step(1, 4, {50}, 200, 0);
  p.steps[1].trigger_mode = static_cast<uint8_t>(TriggerMode::kFrameWindow);
  return p;
}

TEST(Program, ValidProgramPasses) { EXPECT_TRUE(validate(two_steps(), Limits{}).ok()); }

TEST(Program, StepOnTimeIsWarmUpExposuresAndTheGapsBetweenThem) {
  const Program p = two_steps();
  EXPECT_EQ(step_on_us(p.steps[0]), 1000u + 100u + 100u + 400u);  // one gap between two exposures
  EXPECT_EQ(step_on_us(p.steps[1]), 200u + 50u);
  Step none = step(0, 0, {}, 300, 100);
  EXPECT_EQ(step_on_us(none), 300u);
}

struct Case {
  const char* name;
  void (*mutate)(Program&);
  Status expect;
  uint32_t detail;
};

TEST(Program, EveryInvalidClassHasItsError) {
  const Case cases[] = {
      {"empty", [](Program& p) { p.n_steps = 0; }, Status::kEmptyProgram, 0},
      {"steps", [](Program& p) { p.n_steps = kMaxSteps + 1; }, Status::kTooManySteps, kMaxSteps + 1},
      {"set", [](Program& p) { p.steps[1].set = 2; }, Status::kUnknownSet, 1},
      {"channel", [](Program& p) { p.steps[0].channel = 5; }, Status::kUnknownChannel, 0},
      {"level0", [](Program& p) { p.steps[1].level = 0; }, Status::kLevelOutOfRange, 1},
      {"level", [](Program& p) { p.steps[1].level = 4096; }, Status::kLevelOutOfRange, 1},
      {"mode", [](Program& p) { p.steps[0].trigger_mode = 2; }, Status::kBadTriggerMode, 0},
      {"noexp", [](Program& p) { p.steps[1].n_exposures = 0; }, Status::kNoExposures, 1},
      {"nexp", [](Program& p) { p.steps[1].n_exposures = kMaxExposures + 1; }, Status::kTooManyExposures,
       1 | (kMaxExposures + 1) << 8},
      {"exp_short", [](Program& p) { p.steps[0].exposure_us[1] = 9; }, Status::kExposureOutOfRange,
       0 | 1 << 8},
      {"exp_long", [](Program& p) { p.steps[1].exposure_us[0] = 10'000'001; }, Status::kExposureOutOfRange,
       1},
      {"warmup", [](Program& p) { p.steps[0].warmup_us = 10'000'001; }, Status::kWarmupOutOfRange, 0},
      {"gap", [](Program& p) { p.steps[0].gap_us = 10'000'001; }, Status::kGapOutOfRange, 0},
      {"step_gap", [](Program& p) { p.step_gap_us = 10'000'001; }, Status::kGapOutOfRange, 0xFF},
      {"on_time",
       [](Program& p) {
         p.steps[0] = step(0, 0, {10'000'000, 10'000'000, 10'000'000}, 10, 10);  // 30 s + 30 µs
       },
       Status::kLedOnTooLong, 0},
  };
  for (const Case& c : cases) {
    Program p = two_steps();
    c.mutate(p);
    const Verdict v = validate(p, Limits{});
    EXPECT_EQ(v.status, c.expect) << c.name << ": got " << status_name(v.status);
    EXPECT_EQ(v.detail, c.detail) << c.name;
  }
}

TEST(Program, DurationLimit) {
  Program p;
  p.n_steps = 32;
  // 32 steps of ~9.99 s each with 10 s gaps: ~640 s total. Limit it to 600 s.
  for (int i = 0; i < 32; ++i)
    p.steps[i] = step(static_cast<uint8_t>(i % 2), static_cast<uint8_t>(i % 5), {9'990'000}, 0);
  p.step_gap_us = 10'000'000;
  Limits lim;
  EXPECT_TRUE(validate(p, lim).ok());
  lim.max_duration_us = 600'000'000;
  const Verdict v = validate(p, lim);
  EXPECT_EQ(v.status, Status::kDurationTooLong);
  EXPECT_EQ(v.detail, (32u * 9'990'000u + 31u * 10'000'000u) / 1000u);
}

TEST(Program, DutyCycleRule) {
  // The same LED twice: on 1000+100 µs, then off for the gap. Duty = 1100 / (1100 + gap).
  Program p;
  p.n_steps = 2;
  p.steps[0] = step(0, 2, {100}, 1000);
  p.steps[1] = step(0, 2, {100}, 1000);
  p.step_gap_us = 1100;  // exactly 50 %: allowed
  EXPECT_TRUE(validate(p, Limits{}).ok());
  p.step_gap_us = 1099;  // just over 50 %
  const Verdict v = validate(p, Limits{});
  EXPECT_EQ(v.status, Status::kDutyCycleExceeded);
  EXPECT_EQ(v.detail, 0u);
  // Another LED in between counts as off-time for this one.
  p.n_steps = 3;
  p.steps[2] = p.steps[1];
  p.steps[1] = step(1, 0, {100}, 1000);
  EXPECT_TRUE(validate(p, Limits{}).ok());
}

TEST(Edges, HandComputedTicks) {
  const Program p = two_steps();
  Edge e[kMaxEdges];
  uint64_t duration = 0;
  const size_t n = compute_edges(p, Limits{}, e, kMaxEdges, &duration);
  ASSERT_EQ(n, 2u + 4u + 2u + 2u);
  // Step 0 at 500: warm-up 1000 -> exposure 0 [1500, 1600], gap 100 -> exposure 1 [1700, 2100], off 2100.
  // Step 1 at 2100 + 2000 = 4100: warm-up 200 -> window [4300, 4350], off 4350.
  struct X {
    uint64_t t;
    EdgeKind k;
    uint8_t step, exp;
  };
  const X want[] = {{500, EdgeKind::kLedOn, 0, 0},       {1500, EdgeKind::kTriggerStart, 0, 0},
                    {1600, EdgeKind::kTriggerEnd, 0, 0}, {1700, EdgeKind::kTriggerStart, 0, 1},
                    {2100, EdgeKind::kLedOff, 0, 0},     {2100, EdgeKind::kTriggerEnd, 0, 1},
                    {4100, EdgeKind::kLedOn, 1, 0},      {4300, EdgeKind::kWindowStart, 1, 0},
                    {4350, EdgeKind::kLedOff, 1, 0},     {4350, EdgeKind::kWindowEnd, 1, 0}};
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(e[i].tick, want[i].t) << i;
    EXPECT_EQ(e[i].kind, static_cast<uint8_t>(want[i].k)) << i;
    EXPECT_EQ(e[i].step, want[i].step) << i;
    EXPECT_EQ(e[i].exposure, want[i].exp) << i;
  }
  EXPECT_EQ(duration, 4350u);
  EXPECT_EQ(e[0].level, 2000);
  EXPECT_EQ(e[6].set, 1);
  EXPECT_EQ(e[6].channel, 4);
}

TEST(Edges, EqualTicksFollowTheDocumentedOrder) {
  // Zero warm-up, zero gaps, zero step gap: every boundary coincides.
  Program p;
  p.n_steps = 2;
  p.steps[0] = step(0, 0, {100, 100}, 0, 0);
  p.steps[1] = step(0, 1, {100}, 0, 0);
  Edge e[kMaxEdges];
  uint64_t d = 0;
  const size_t n = compute_edges(p, Limits{}, e, kMaxEdges, &d);
  ASSERT_EQ(n, 10u);
  for (size_t i = 1; i < n; ++i) {
    ASSERT_TRUE(e[i - 1].tick < e[i].tick || (e[i - 1].tick == e[i].tick && e[i - 1].kind <= e[i].kind)) << i;
  }
  // At tick 0: LED on before trigger start.
  EXPECT_EQ(e[0].kind, static_cast<uint8_t>(EdgeKind::kLedOn));
  EXPECT_EQ(e[1].kind, static_cast<uint8_t>(EdgeKind::kTriggerStart));
  // At tick 100: end of exposure 0 before start of exposure 1.
  EXPECT_EQ(e[2].kind, static_cast<uint8_t>(EdgeKind::kTriggerEnd));
  EXPECT_EQ(e[3].kind, static_cast<uint8_t>(EdgeKind::kTriggerStart));
  // At tick 200: LED 0 off, trigger released, LED 1 on, trigger start — in that order.
  EXPECT_EQ(e[4].tick, 200u);
  EXPECT_EQ(e[4].kind, static_cast<uint8_t>(EdgeKind::kLedOff));
  EXPECT_EQ(e[5].kind, static_cast<uint8_t>(EdgeKind::kTriggerEnd));
  EXPECT_EQ(e[6].kind, static_cast<uint8_t>(EdgeKind::kLedOn));
  EXPECT_EQ(e[7].kind, static_cast<uint8_t>(EdgeKind::kTriggerStart));
}

TEST(Edges, TicksScaleWithTheTimerRate) {
  Limits lim;
  lim.ticks_per_us = 25;  // mps2-an386 TIMER at 25 MHz
  Edge e[kMaxEdges];
  uint64_t d = 0;
  compute_edges(two_steps(), lim, e, kMaxEdges, &d);
  EXPECT_EQ(e[1].tick, 1500u * 25u);
  EXPECT_EQ(d, 4350u * 25u);
  EXPECT_EQ(compute_edges(two_steps(), lim, e, 3, &d), 0u);  // too small a buffer
}

TEST(WireFormat, RoundTripAndHash) {
  const Program p = two_steps();
  uint8_t buf[kMaxPayload];
  const size_t n = encode_program(p, buf, sizeof buf);
  ASSERT_EQ(n, 13u + (14u + 8u) + (14u + 4u));
  Program q;
  ASSERT_TRUE(decode_program(buf, n, &q).ok());
  EXPECT_EQ(q.id, 7u);
  EXPECT_EQ(q.steps[0].exposure_us[1], 400u);
  EXPECT_EQ(q.steps[1].trigger_mode, 1);
  EXPECT_EQ(program_hash(q), program_hash(p));
  EXPECT_EQ(program_hash(p), crc32(buf, n));
  q.steps[0].exposure_us[1] = 401;
  EXPECT_NE(program_hash(q), program_hash(p));
  EXPECT_EQ(decode_program(buf, n - 1, &q).status, Status::kBadPayload);
  buf[12] = 40;  // step count
  EXPECT_EQ(decode_program(buf, n, &q).status, Status::kTooManySteps);
  buf[12] = 2;
  buf[13 + 13] = 9;  // step 0 exposure count
  const Verdict v = decode_program(buf, n, &q);
  EXPECT_EQ(v.status, Status::kTooManyExposures);
  EXPECT_EQ(v.detail, 9u << 8);
}

}  // namespace
}  // namespace appfab::fw
