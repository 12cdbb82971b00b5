// End-to-end: plan on synthetic surfaces with known geometry, write RML-1 / G-code, and check the
// independent verifier's simulated surface against the design and the scallop formula.
#include "appfab/cam/verify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>

#include "appfab/cam/post.h"
#include "appfab/cam/toolpath.h"
#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "synthetic.h"

namespace appfab::cam {
namespace {

using testing::cap_surface;
using testing::flat_surface;
using testing::mesa_surface;
using testing::temp_dir;

VerifyReport plan_and_verify(const HeightMap& m, const std::string& machine, const std::string& tool,
                             double step, double sx, double sz, Language lang, const std::string& name,
                             Plan* out = nullptr, Raster raster = Raster::kX) {
  const Machine mc = load_machine(machine);
  PlanOptions o;
  o.tool = parse_tool(tool);
  o.stepover_mm = step;
  o.stock.x_mm = o.stock.y_mm = sx;
  o.stock.z_mm = sz;
  o.raster = raster;
  o.output_step_mm = lang == Language::kRml1 ? 0.01 : 0.001;
  const Plan plan = plan_toolpath(m, mc, o);
  const std::string path = temp_dir("verify") + "/" + name;
  write_plan(plan, path, lang);
  if (out) *out = plan;
  return verify_toolpath(path, mc, {tool}, m);
}

TEST(Verify, BallOnAFlatLeavesExactlyThePredictedScallop) {
  // Lines at -R + k s with R = 0.525, s = 0.3 lie on sample rows and their cusps too (p = 0.05).
  const HeightMap m = flat_surface(8, 0.05, 2.0f);
  Plan plan;
  const auto rep =
      plan_and_verify(m, "generic-gcode", "ball:1.05", 0.3, 14, 4, Language::kGcode, "flat.nc", &plan);
  EXPECT_TRUE(rep.ok()) << (rep.violations.empty() ? "" : rep.violations[0].message);
  // Only the links between lines cross sample rows, where the ball dips by its profile at p/2.
  EXPECT_LT(rep.gouge.mm, parse_tool("ball:1.05").profile_mm(0.025) + 1e-5);
  EXPECT_NEAR(rep.deviation.mm, plan.summary.scallop_mm, 1e-4);
  EXPECT_NEAR(plan.summary.scallop_mm, 0.525 - std::sqrt(0.525 * 0.525 - 0.15 * 0.15), 1e-12);
}

TEST(Verify, VbitOnSteepWallsRmlNoGougeAndScallopDeviation) {
  // Mesa with 70-degree walls (the 30-degree V-bit's flank is at 75 degrees): every point reachable.
  // s = 0.3 and R = 1 put the flat-area cusps on sample centres (p = 0.1).
  const HeightMap m = mesa_surface(8, 0.1, 1.0, 2.0, 70, 3);
  Plan plan;
  const auto rep =
      plan_and_verify(m, "roland-egx600", "vbit:30:0.1:2", 0.3, 14, 4, Language::kRml1, "mesa.rml", &plan);
  EXPECT_TRUE(rep.ok()) << (rep.violations.empty() ? "" : rep.violations[0].message);
  EXPECT_LT(rep.gouge.mm, 0.01);
  // RML-1 rounds to 0.01 mm: the deviation matches the scallop to that step.
  EXPECT_NEAR(rep.deviation.mm, plan.summary.scallop_mm, 0.011);
  EXPECT_GT(rep.rms_deviation_mm, 0.0);
}

TEST(Verify, NoGougeBetweenToolpointsWhereTheTipHeightCrests) {
  // Isolated pillars (one sample each, 0.1 mm tall): a V-bit passing over one rides on it while it
  // is under the tip flat and drops at the flank's slope k = 3.73 once it leaves it, so the tip height
  // along the line has a sharp crest there, and a straight move between toolpoints h = 0.01 mm apart
  // passes up to k h / 4 = 0.0093 mm below it (plus the 0.002 mm simplification tolerance; G-code
  // rounds Z up by at most 0.001 mm, which hides little). Checking the quarter points leaves at most
  // k (h / 4) / 4 = 0.0023 mm + 0.002 mm. On the lens's pixel the toolpoints fall at every phase.
  HeightMap m = flat_surface(4, 0.0473, 1.0f);
  for (int j = 2; j < m.ny; j += 5)
    for (int i = 3 + j % 3; i < m.nx; i += 6) m.at(i, j) = 1.1f;
  for (double step : {0.13, 0.17}) {
    const auto rep =
        plan_and_verify(m, "generic-gcode", "vbit:30:0.1:2", step, 10, 2, Language::kGcode, "pillars.nc");
    EXPECT_TRUE(rep.ok()) << (rep.violations.empty() ? "" : rep.violations[0].message);
    EXPECT_LT(rep.gouge.mm, 0.005) << "step-over " << step << " at " << rep.gouge.x_mm << ", "
                                   << rep.gouge.y_mm;
  }
}

TEST(Verify, GentleDomeBothDirections) {
  // A sphere of radius 20 mm seen within 4 mm of its pole (slopes up to about 12 degrees).
  const HeightMap m = cap_surface(8, 0.05, -17.0, 20, 20);
  Plan plan;
  const auto rep = plan_and_verify(m, "generic-gcode", "ball:1.05", 0.3, 14, 5, Language::kGcode, "dome.nc",
                                   &plan, Raster::kBoth);
  EXPECT_TRUE(rep.ok()) << (rep.violations.empty() ? "" : rep.violations[0].message);
  EXPECT_LT(rep.gouge.mm, 0.01);
  // On a slope theta across the passes the vertical cusp is the flat one with the step stretched
  // to s / cos(theta), divided by cos(theta); the dome's convexity only lowers it.
  const double th = std::atan(4 * std::sqrt(2.0) / std::sqrt(400 - 32.0)), R = 0.525;
  const double s2 = 0.15 / std::cos(th), bound = (R - std::sqrt(R * R - s2 * s2)) / std::cos(th);
  // Inside (1 mm from the map's edges, where the floor around the design meets the dome's lowest
  // samples) the cusps obey that bound.
  double inner = 0;
  const HeightMap& mc = rep.machined;
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      if (m.x_mm(i) < 1 || m.x_mm(i) > 7 || m.y_mm(j) < 1 || m.y_mm(j) > 7) continue;
      const int si = static_cast<int>(std::lround((m.x_mm(i) - mc.origin_x_mm) / mc.pixel_mm - 0.5));
      const int sj = static_cast<int>(std::lround((m.y_mm(j) - mc.origin_y_mm) / mc.pixel_mm - 0.5));
      inner = std::max(inner, static_cast<double>(mc.at(si, sj)) - m.at(i, j));
    }
  EXPECT_LE(inner, bound + 1e-4);
  EXPECT_GT(rep.deviation.mm, 0.25 * plan.summary.scallop_mm);
}

std::string gcode_with_setup(const std::string& body) {
  // Stock 10 x 10 x 4 mm, corner at (0, 0), model origin, safe Z 9 (top 4 + 5).
  return "(appfab-setup origin=\"model\")\n(appfab-setup stock_x0_mm=0)\n(appfab-setup stock_y0_mm=0)\n"
         "(appfab-setup stock_mm=[10,10,4])\n(appfab-setup clamp_margin_mm=0)\n(appfab-setup "
         "safe_clearance_mm=5)\n"
         "(appfab-setup safe_z_model_mm=9)\n(appfab-setup offset_mm=[0,0,0])\nG21 G90\n" +
         body;
}

VerifyReport verify_text(const std::string& text, const std::string& machine = "generic-gcode",
                         const std::string& tool = "flat:1") {
  const std::string path = temp_dir("viol") + "/t.nc";
  write_file_atomic(path, text);
  HeightMap design(60, 60, 0.1, 2, 2, 1.0f);  // a flat design at z = 1 in [2, 8]^2
  return verify_toolpath(path, load_machine(machine), {tool}, design);
}

bool has(const VerifyReport& r, const std::string& what) {
  for (const auto& v : r.violations)
    if (v.message.find(what) != std::string::npos) return true;
  return false;
}

TEST(Verify, FlagsEveryKindOfViolation) {
  // A rapid through the stock.
  auto r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG0 Z2\nM5\nM2\n"));
  EXPECT_TRUE(has(r, "rapid move cuts")) << (r.violations.empty() ? "" : r.violations[0].message);
  // A gouge 0.5 mm below the design.
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG1 Z0.5 F60\nG0 Z9\nM5\nM2\n"));
  EXPECT_TRUE(has(r, "gouge of 0.5"));
  EXPECT_NEAR(r.gouge.mm, 0.5, 1e-6);
  // Too fast a feed.
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG1 Z3 F60000\nG0 Z9\nM5\nM2\n"));
  EXPECT_TRUE(has(r, "feed 1000 mm/s outside"));
  // Spindle off while cutting; spindle speed out of range.
  r = verify_text(gcode_with_setup("G0 X5 Y5 Z9\nG1 Z3 F60\nG0 Z9\nM2\n"));
  EXPECT_TRUE(has(r, "spindle off"));
  r = verify_text(gcode_with_setup("S90000 M3\nG0 X5 Y5 Z9\nG1 Z3 F60\nG0 Z9\nM5\nM2\n"));
  EXPECT_TRUE(has(r, "rpm outside"));
  // Leaving the stock below its top, and the machine envelope.
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG1 Z3 F60\nG1 X12\nG0 Z9\nM5\nM2\n"));
  EXPECT_TRUE(has(r, "leaves the stock footprint"));
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG0 X900\nM5\nM2\n"));
  EXPECT_TRUE(has(r, "work area"));
  EXPECT_FALSE(r.ok());
  // A 90-degree V-bit of 2 mm has a 1 mm cone: plunged 1.5 mm into the stock its shank rubs 0.5 mm
  // (not when plunged 0.9 mm).
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG1 Z2.5 F60\nG0 Z9\nM5\nM2\n"), "generic-gcode",
                  "vbit:90:0:2");
  EXPECT_TRUE(has(r, "material 0.5 mm above the tool's cutting length (1 mm) at x "))
      << (r.violations.empty() ? "" : r.violations[0].message);
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG1 Z3.1 F60\nG1 X6 Z3.2\nG0 Z9\nM5\nM2\n"),
                  "generic-gcode", "vbit:90:0:2");
  EXPECT_TRUE(r.ok()) << (r.violations.empty() ? "" : r.violations[0].message);
  // A clean cut at the design height passes (the tool stays over the stock).
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG1 Z1 F60\nG0 Z9\nM5\nM2\n"));
  EXPECT_TRUE(r.ok()) << (r.violations.empty() ? "" : r.violations[0].message);
}

// The first violation of a kind, or null.
const Violation* first_of(const VerifyReport& r, ViolationKind kind) {
  for (const auto& v : r.violations)
    if (v.kind == kind) return &v;
  return nullptr;
}

TEST(Verify, ViolationsAreTypedWithTheirLineValueAndPlace) {
  // gcode_with_setup's header is 9 lines: the body's first line is line 10.
  auto r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG0 Z2\nM5\nM2\n"));
  const Violation* v = first_of(r, ViolationKind::kRapidCut);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->line, 12);
  EXPECT_NEAR(v->value, 2.0, 1e-6);  // the stock top is at 4 mm
  EXPECT_EQ(v->message, "line 12: a rapid move cuts 2 mm of material");
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG1 Z3 F60000\nG0 Z9\nM5\nM2\n"));
  v = first_of(r, ViolationKind::kFeed);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->line, 12);
  EXPECT_DOUBLE_EQ(v->value, 1000.0);
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG1 Z-1 F60\nG0 Z9\nM5\nM2\n"));
  v = first_of(r, ViolationKind::kBelowStock);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->line, 12);
  EXPECT_DOUBLE_EQ(v->value, -1.0);
  v = first_of(r, ViolationKind::kGouge);  // the whole job: no line
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->line, 0);
  EXPECT_NEAR(v->value, 2.0, 1e-6);  // the design is at z = 1
  EXPECT_EQ(v->value, r.gouge.mm);
  std::ostringstream where;  // as the messages write lengths: 6 significant digits
  where.precision(6);
  where << "x " << r.gouge.x_mm << ", y " << r.gouge.y_mm;
  EXPECT_EQ(v->where, where.str());
  EXPECT_LE(std::hypot(r.gouge.x_mm - 5, r.gouge.y_mm - 5), 0.5);  // under the plunge
  EXPECT_NE(v->message.find("gouge of 2 mm below the design at " + v->where + " mm"), std::string::npos)
      << v->message;
  r = verify_text(gcode_with_setup("S10000 M3\nG0 X5 Y5 Z9\nG1 Z2.5 F60\nG0 Z9\nM5\nM2\n"), "generic-gcode",
                  "vbit:90:0:2");
  v = first_of(r, ViolationKind::kShankRub);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->line, 12);
  EXPECT_NEAR(v->value, 0.5, 1e-6);
  EXPECT_NE(v->message.find(" at " + v->where + " (model frame)"), std::string::npos) << v->message;
  // The count covers every violation; the list keeps the first max_violations_listed.
  EXPECT_EQ(r.violation_count, static_cast<long>(r.violations.size()));
}

TEST(Verify, ToolShapesFromSpecs) {
  const VerifierTool flat = verifier_tool("flat:2"), ball = verifier_tool("ball:2"),
                     vbit = verifier_tool("vbit:90:0.2:2");
  EXPECT_EQ(flat.shape, VerifierTool::Shape::kFlat);
  EXPECT_EQ(ball.shape, VerifierTool::Shape::kBall);
  EXPECT_EQ(vbit.shape, VerifierTool::Shape::kVBit);
  EXPECT_EQ(flat.height_at(0.6), 0.0);
  EXPECT_NEAR(ball.height_at(0.6), 0.2, 1e-12);  // 1 - sqrt(1 - 0.36)
  EXPECT_NEAR(vbit.height_at(0.6), 0.5, 1e-12);  // (0.6 - 0.1) / tan(45 deg)
  EXPECT_NEAR(vbit.cutting_length_mm, 0.9, 1e-12);
  EXPECT_TRUE(std::isinf(ball.cutting_length_mm));
  EXPECT_NEAR(ball.reach_mm(0.2), 0.6, 1e-12);
  EXPECT_NEAR(vbit.reach_mm(0.5), 0.6, 1e-12);
  EXPECT_EQ(flat.reach_mm(0.1), 1.0);
}

TEST(Verify, SweptVolumeIsExactForASlopedMove) {
  // A 90-degree V-bit (no flat, surface height = distance from the axis) plunges at (2, 5) to z = 3
  // and then moves down-slope to (8, 5, 1). Every stock cell must end at the lowest tool surface
  // over it during the two moves, which a dense scan of the moves gives independently.
  const std::string path = temp_dir("swept") + "/s.nc";
  write_file_atomic(path, gcode_with_setup("S10000 M3\nG0 X2 Y5 Z9\nG1 Z3 F60\nG1 X8 Z1\nG0 Z9\nM5\nM2\n"));
  HeightMap design(100, 100, 0.1, 0, 0, 0.0f);
  const auto r = verify_toolpath(path, load_machine("generic-gcode"), {"vbit:90:0:4"}, design);
  const HeightMap& s = r.machined;
  for (int i = 0; i < s.nx; i += 7)
    for (int j = 0; j < s.ny; j += 5) {
      const double px = s.x_mm(i), py = s.y_mm(j);
      double best = 4.0;                  // the stock top
      for (int k = 0; k <= 20000; ++k) {  // the plunge and the slope, densely
        const double t = k / 20000.0;
        const double d1 = std::hypot(px - 2, py - 5);
        if (d1 <= 2) best = std::min(best, 9 - 6 * t + d1);
        const double x = 2 + 6 * t, z = 3 - 2 * t, d2 = std::hypot(px - x, py - 5);
        if (d2 <= 2) best = std::min(best, z + d2);
      }
      EXPECT_NEAR(s.at(i, j), best, 2e-4) << px << "," << py;
    }
}

// The fast sweep skips blocks and cells by exact bounds; it must give the same stock, bit for bit,
// as evaluating every cell under the tool.
void expect_same(const VerifyReport& fast, const VerifyReport& ref) {
  ASSERT_EQ(fast.machined.nx, ref.machined.nx);
  ASSERT_EQ(fast.machined.ny, ref.machined.ny);
  long differ = 0;
  for (int j = 0; j < ref.machined.ny; ++j)
    for (int i = 0; i < ref.machined.nx; ++i) differ += fast.machined.at(i, j) != ref.machined.at(i, j);
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(fast.deviation.mm, ref.deviation.mm);
  EXPECT_EQ(fast.rms_deviation_mm, ref.rms_deviation_mm);
  EXPECT_EQ(fast.gouge.mm, ref.gouge.mm);
  EXPECT_EQ(fast.violations, ref.violations);
  EXPECT_EQ(fast.violation_count, ref.violation_count);
}

TEST(Verify, FastSweepEqualsBruteForceOnPlannedJobs) {
  const HeightMap mesa = mesa_surface(6, 0.05, 1.0, 2.0, 70, 2);
  const Machine mc = load_machine("roland-egx600");
  PlanOptions o = testing::rough_finish_options("vbit:30:0.1:2", "flat:1", 0.25, 10, 4, 0.01);
  o.stepdown_mm = 1.0;
  o.raster = Raster::kBoth;
  const std::string path = temp_dir("brute") + "/mesa.rml";
  write_plan(plan_toolpath(mesa, mc, o), path, Language::kRml1);
  VerifyOptions brute;
  brute.brute_force = true;
  const std::vector<std::string> tools{"flat:1", "vbit:30:0.1:2"};
  expect_same(verify_toolpath(path, mc, tools, mesa), verify_toolpath(path, mc, tools, mesa, brute));

  const HeightMap dome = cap_surface(6, 0.05, -17.0, 20, 20);
  o.tool = parse_tool("ball:1");
  o.rough = false;
  o.stock.z_mm = 5;
  o.raster = Raster::kX;
  o.output_step_mm = 0.001;
  const std::string gpath = temp_dir("brute") + "/dome.nc";
  write_plan(plan_toolpath(dome, load_machine("generic-gcode"), o), gpath, Language::kGcode);
  const Machine gm = load_machine("generic-gcode");
  expect_same(verify_toolpath(gpath, gm, {"ball:1"}, dome),
              verify_toolpath(gpath, gm, {"ball:1"}, dome, brute));
}

TEST(Verify, FastSweepEqualsBruteForceOnRandomMoves) {
  // Random sloped, diagonal, vertical and rapid moves (some cutting with rapids: violations), for
  // the three tool shapes, starting from a stock already carved by earlier moves.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(0.5, 9.5), zz(0.2, 4.5), u(0, 1);
  const HeightMap design(100, 100, 0.1, 0, 0, 0.0f);
  for (const std::string tool : {"vbit:30:0.1:3", "vbit:90:0:4", "ball:2", "flat:1.5"}) {
    std::ostringstream body;
    body << "S10000 M3\nG0 X5 Y5 Z9\n";
    for (int k = 0; k < 150; ++k) {
      const double r = u(rng);
      body.precision(4);
      if (r < 0.1)
        body << "G1 Z" << zz(rng) << " F60\n";  // a plunge
      else if (r < 0.2)
        body << "G0 X" << xy(rng) << " Y" << xy(rng) << "\n";  // a rapid at the current height
      else if (r < 0.4)
        body << "G1 X" << xy(rng) << " F60\n";  // along X at the current height
      else
        body << "G1 X" << xy(rng) << " Y" << xy(rng) << " Z" << zz(rng) << " F60\n";
    }
    body << "G0 Z9\nM5\nM2\n";
    const std::string path = temp_dir("brute_rand") + "/r.nc";
    write_file_atomic(path, gcode_with_setup(body.str()));
    const Machine gm = load_machine("generic-gcode");
    VerifyOptions brute;
    brute.brute_force = true;
    SCOPED_TRACE(tool);
    const auto fast = verify_toolpath(path, gm, {tool}, design);
    EXPECT_FALSE(fast.ok());  // some rapids cut
    expect_same(fast, verify_toolpath(path, gm, {tool}, design, brute));
  }
}

// The opening by brute force: every tip over every sample within the radius, no early stop.
HeightMap brute_opening(const HeightMap& d, const VerifierTool& t) {
  const int K = static_cast<int>(std::floor(t.radius_mm / d.pixel_mm + 1e-9));
  const float floor_z = d.z_range().first;
  auto D = [&](int i, int j) { return i < 0 || j < 0 || i >= d.nx || j >= d.ny ? floor_z : d.at(i, j); };
  auto h = [&](int di, int dj) {
    const double r = std::hypot(di * d.pixel_mm, dj * d.pixel_mm);
    return r <= t.radius_mm ? static_cast<float>(t.height_at(r)) : std::numeric_limits<float>::quiet_NaN();
  };
  const int W = d.nx + 2 * K, H = d.ny + 2 * K;
  std::vector<float> tip(static_cast<std::size_t>(W) * H, -std::numeric_limits<float>::infinity());
  for (int tj = -K; tj < d.ny + K; ++tj)
    for (int ti = -K; ti < d.nx + K; ++ti)
      for (int dj = -K; dj <= K; ++dj)
        for (int di = -K; di <= K; ++di) {
          const float k = h(di, dj);
          if (k == k) {
            float& v = tip[static_cast<std::size_t>(tj + K) * W + ti + K];
            v = std::max(v, D(ti + di, tj + dj) - k);
          }
        }
  HeightMap env = d;
  for (int j = 0; j < d.ny; ++j)
    for (int i = 0; i < d.nx; ++i) {
      float best = std::numeric_limits<float>::infinity();
      for (int dj = -K; dj <= K; ++dj)
        for (int di = -K; di <= K; ++di) {
          const float k = h(di, dj);
          if (k == k) best = std::min(best, tip[static_cast<std::size_t>(j + K + dj) * W + i + K + di] + k);
        }
      env.at(i, j) = best;
    }
  return env;
}

TEST(Verify, ReachableSurfaceEqualsBruteForceAndFindsNarrowSlots) {
  // A mesa with 70-degree walls, a slot 0.2 mm wide and 1 mm deep across its plateau, and a pit.
  HeightMap m = mesa_surface(4, 0.05, 1.0, 2.0, 70, 2);
  for (int j = 0; j < m.ny; ++j)
    for (int i = 36; i < 40; ++i) m.at(i, j) -= 1.0f;  // x in [1.8, 2.0]
  m.at(20, 20) += 0.7f;                                // a spike
  for (const std::string spec : {"vbit:30:0.1:1", "vbit:90:0:1.2", "ball:0.6", "flat:0.5"}) {
    SCOPED_TRACE(spec);
    const VerifierTool t = verifier_tool(spec);
    const HeightMap env = reachable_surface(m, t), ref = brute_opening(m, t);
    long differ = 0, below = 0;
    for (std::size_t k = 0; k < env.z_mm.size(); ++k)
      differ += env.z_mm[k] != ref.z_mm[k], below += env.z_mm[k] < m.z_mm[k] - 1e-5f;
    EXPECT_EQ(differ, 0);
    EXPECT_EQ(below, 0);  // an opening never goes below the design (but for float rounding)
  }
  // The 90-degree V-bit (cone slope 1, sharp tip) gets 0.1 mm into the 0.2 mm slot at best; the
  // sampled slot's wall samples stand 0.075 mm from its centre samples.
  const HeightMap env = reachable_surface(m, verifier_tool("vbit:90:0:1.2"));
  const double left = env.at(37, 40) - m.at(37, 40);
  EXPECT_GT(left, 0.85);
  EXPECT_LT(left, 0.95);
}

TEST(Verify, NoGougeWhereTheToolDropsOffACliffAtTheMapEdge) {
  // A block 5 mm above its floor (outside the map the design is its lowest level, here one corner
  // sample), taller than the 30-degree V-bit's cone (0.95 mm x 3.73 = 3.5 mm): past the edge the
  // tip height falls by 5 mm between two neighbouring toolpoints, and a straight move between them
  // would let the cone's rim cut into the edge. Found by the verifier on the full-size lens.
  HeightMap m = flat_surface(4, 0.05, 6.0f);
  m.at(0, 0) = 1.0f;
  for (const Language lang : {Language::kGcode, Language::kRml1}) {
    const bool rml = lang == Language::kRml1;
    const Machine mc = load_machine(rml ? "roland-egx600" : "generic-gcode");
    PlanOptions o = testing::rough_finish_options("vbit:30:0.1:2", "flat:1", 0.3, 10, 7, rml ? 0.01 : 0.001);
    o.reach_tol_mm = 10;  // the corner sample is a pit no tool gets into
    const std::string path = temp_dir("cliff") + (rml ? "/cliff.rml" : "/cliff.nc");
    write_plan(plan_toolpath(m, mc, o), path, lang);
    VerifyOptions vo;
    vo.max_violations_listed = 100000;
    const auto rep = verify_toolpath(path, mc, {"flat:1", "vbit:30:0.1:2"}, m, vo);
    EXPECT_LT(rep.gouge.mm, 0.01) << path << " at " << rep.gouge.x_mm << ", " << rep.gouge.y_mm;
    // The roughing takes the stock beside the wall and on its rim (roughing.cpp): the V-bit, whose
    // tip drops to the floor past the wall, meets nothing above its cone.
    std::string listed;
    for (const auto& v : rep.violations) listed += v.message + "\n";
    EXPECT_EQ(rep.violation_count, 0) << path << "\n" << listed;
  }
}

TEST(Verify, NoShankRubBesideWallsTallerThanTheConeInAnyDirection) {
  // A round boss and a block turned 30 degrees, 5 mm above the floor: walls taller than the
  // 30-degree V-bit's 3.5 mm cone, facing every direction, not only along the roughing rows. A
  // V-bit past such a wall has its tip on the floor and its shank beside the wall, so whatever the
  // flat end leaves there (its allowance beside the wall, ledges between its rows, allowance on the
  // rim) the shank meets: planned by d54a890 the verifier found 164 (G-code) and 175 (RML-1)
  // shank rubs here, up to 1.75 mm (block + allowance - floor - cone: stock the roughing never cut).
  const HeightMap m = testing::towers_surface(0.05, 1.0, 5.0);
  for (const Language lang : {Language::kGcode, Language::kRml1}) {
    const bool rml = lang == Language::kRml1;
    const Machine mc = load_machine(rml ? "roland-egx600" : "generic-gcode");
    PlanOptions o = testing::rough_finish_options("vbit:30:0.1:2", "flat:1", 0.3, 14, 7, rml ? 0.01 : 0.001);
    o.reach_tol_mm = 10;  // the gaps between the towers are narrower than the V-bit reaches into
    const std::string path = temp_dir("towers") + (rml ? "/towers.rml" : "/towers.nc");
    write_plan(plan_toolpath(m, mc, o), path, lang);
    VerifyOptions vo;
    vo.max_violations_listed = 20;
    const auto rep = verify_toolpath(path, mc, {"flat:1", "vbit:30:0.1:2"}, m, vo);
    std::string listed;
    for (const auto& v : rep.violations) listed += v.message + "\n";
    EXPECT_EQ(rep.violation_count, 0) << path << "\n" << listed;
    EXPECT_LT(rep.gouge.mm, 0.01) << path << " at " << rep.gouge.x_mm << ", " << rep.gouge.y_mm;
  }
}

// A job cut short (a failed copy or transfer: the file ends mid-number, without its M5/M2, or
// between operations) does not end as the planner ends it and fails verification; so does a file
// in a language the machine does not take.
bool any_violation(const VerifyReport& r, const std::string& what) {
  for (const auto& v : r.violations)
    if (v.message.find(what) != std::string::npos) return true;
  return false;
}

TEST(Verify, TruncatedJobsFail) {
  const HeightMap m = mesa_surface(6, 0.1, 1.0, 2.0, 70, 2);
  for (const Language lang : {Language::kGcode, Language::kRml1}) {
    const bool rml = lang == Language::kRml1;
    const Machine mc = load_machine(rml ? "roland-egx600" : "generic-gcode");
    const PlanOptions o =
        testing::rough_finish_options("vbit:30:0.1:2", "flat:1", 0.3, 10, 4, rml ? 0.01 : 0.001);
    const std::string dir = temp_dir("trunc");
    const std::string full_path = dir + (rml ? "/job.rml" : "/job.nc");
    write_plan(plan_toolpath(m, mc, o), full_path, lang);
    const std::vector<std::string> tools = {"flat:1", "vbit:30:0.1:2"};
    const auto full = verify_toolpath(full_path, mc, tools, m);
    ASSERT_TRUE(full.ok()) << (full.violations.empty() ? "" : full.violations[0].message);
    const std::string text = read_file(full_path);
    const std::string summary = read_file(full_path + ".json");

    // Cuts: half the file; mid-number in the last operation; just before the last spindle stop;
    // right after the first operation's spindle stop (a whole operation missing).
    const std::string stop = rml ? "!MC0;" : "M5\n";
    const std::size_t last_stop = text.rfind(stop), first_stop = text.find(stop);
    ASSERT_NE(first_stop, last_stop);  // two operations: roughing, finishing
    std::size_t mid_number = text.rfind('.', last_stop) + 2;
    if (rml) mid_number = text.rfind(',', last_stop) + 2;
    const std::vector<std::pair<std::size_t, std::string>> cuts = {
        {text.size() / 2, "half"},
        {mid_number, "mid-number"},
        {last_stop, "before the last spindle stop"},
        {first_stop + stop.size(), "after the first operation"}};
    int reported = 0;  // cuts on a command boundary parse: the verifier's checks must catch them
    for (const auto& [n, name] : cuts) {
      const std::string cut_path = dir + "/cut" + (rml ? ".rml" : ".nc");
      write_file_atomic(cut_path, text.substr(0, n));
      write_file_atomic(cut_path + ".json", summary);  // the summary of the complete job beside it
      // A cut inside a command is a format error naming the line; any other cut is a violation.
      try {
        const auto rep = verify_toolpath(cut_path, mc, tools, m);
        EXPECT_FALSE(rep.ok()) << (rml ? "RML-1 " : "G-code ") << name << " (" << n << " of " << text.size()
                               << " bytes)";
        EXPECT_TRUE(any_violation(rep, "truncated")) << name;
        ++reported;
      } catch (const Error& e) {
        EXPECT_EQ(e.code(), ErrorCode::kFormat) << name << ": " << e.what();
      }
    }
    EXPECT_GE(reported, 2) << (rml ? "RML-1" : "G-code");
    // The G-code cut also fails without a summary (the set-up is in its header).
    if (!rml) {
      const std::string bare = dir + "/bare.nc";
      write_file_atomic(bare, text.substr(0, last_stop));
      const auto rep = verify_toolpath(bare, mc, tools, m);
      EXPECT_TRUE(any_violation(rep, "no M2/M30")) << "G-code without its end";
    }
  }
}

TEST(Verify, AFileInALanguageTheMachineDoesNotTakeFails) {
  const HeightMap m = mesa_surface(6, 0.1, 1.0, 2.0, 70, 2);
  const PlanOptions o = testing::rough_finish_options("vbit:30:0.1:2", "flat:1", 0.3, 10, 4, 0.001);
  const std::string path = temp_dir("lang") + "/job.nc";
  write_plan(plan_toolpath(m, load_machine("generic-gcode"), o), path, Language::kGcode);
  const auto rep = verify_toolpath(path, load_machine("roland-egx600"), {"flat:1", "vbit:30:0.1:2"}, m);
  EXPECT_FALSE(rep.ok());
  EXPECT_TRUE(any_violation(rep, "takes RML-1 only"));
}

TEST(Verify, RejectsMalformedFiles) {
  EXPECT_THROW(verify_text(gcode_with_setup("G1 X1 Y1 Z1\n")), Error);  // no feed
  EXPECT_THROW(verify_text(gcode_with_setup("G0 X1 Q5\n")), Error);
  EXPECT_THROW(parse_rml_text(";;^IN;V10;Z1,2;", "t.rml"), Error);
  EXPECT_THROW(parse_rml_text(";;^IN;Z1,2,3;", "t.rml"), Error);  // no speed
  EXPECT_THROW(parse_rml_text(";;^IN;V10;K1;", "t.rml"), Error);
  try {
    (void)parse_toolpath_number("1.5x", "'f.nc'", 7);
    ADD_FAILURE() << "1.5x parsed";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFormat);
    EXPECT_STREQ(e.what(), "'f.nc':7: bad number '1.5x'");
  }
  EXPECT_EQ(parse_toolpath_number("-2.25", "'f.nc'", 7), -2.25);
}

}  // namespace
}  // namespace appfab::cam
