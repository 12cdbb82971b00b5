// End-to-end on the virtual instrument: the calibration chain against what the virtual camera
// rendered (issue 5), LED drift, and bad inputs.
#include "appfab/calibration/virtual_instrument.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "../../camera/tests/half_geometry.h"
#include "appfab/core/error.h"
#include "appfab/device/program_json.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/exr.h"
#include "appfab/io/png.h"

#include "error_of.h"
#include "temp_dir.h"

namespace appfab::calibration {
namespace {
namespace fs = std::filesystem;

using appfab::testing::error_of;

// The reference bench at half resolution (0.1 mm pixels), to keep the suite fast under ASan.
camera::DeviceGeometry small_geometry() { return camera::testing::half_resolution_geometry(); }

VirtualSample sample(double albedo, double sigma_t, const std::string& model = "qd") {
  VirtualSample s;
  s.name = "test";
  s.model = model;
  s.mc_photons = 20000;
  for (double nm : {450.0, 500.0, 550.0, 600.0, 650.0}) s.bands.push_back({nm, albedo, sigma_t, -1});
  return s;
}

using appfab::testing::TempDir;

VirtualRunOptions options(const TempDir& dir, double thickness_mm) {
  VirtualRunOptions o;
  o.geometry = small_geometry();
  o.thickness_mm = thickness_mm;
  o.work_dir = dir.str();
  o.reflectance_exposures_us = {1000, 8000};
  o.profile_exposures_us = {2000, 64000, 2048000};
  return o;
}

// ρ̄ within 0.5 % of what was rendered; profile within its noise where it stands above it.
void expect_matches_truth(const VirtualRunResult& r, const std::string& what) {
  for (std::size_t b = 0; b < r.rendered_rho.size(); ++b) {
    const auto& bm = r.result.measurement.bands[b];
    EXPECT_NEAR(bm.rho / r.rendered_rho[b], 1.0, 0.005) << what << " band " << b;
    double chi2 = 0;
    int n = 0;
    for (std::size_t i = 0; i < bm.r_mm.size(); ++i) {
      const double z = (bm.profile[i] - r.rendered_profile[b][i]) / bm.profile_sigma[i];
      chi2 += z * z;
      ++n;
    }
    EXPECT_LT(chi2 / n, 1.5) << what << " band " << b;
    EXPECT_GT(chi2 / n, 0.6) << what << " band " << b;
  }
}

TEST(VirtualInstrument, CalibratedRhoAndProfileMatchWhatWasRenderedAcrossTheRange) {
  struct Case {
    double albedo, sigma_t, d;
  };
  for (const Case c : {Case{0.9, 1.0, 40.0}, Case{0.99, 30.0, 10.0}, Case{0.9999, 2000.0, 2.0}}) {
    TempDir dir("appfab_vi_range");
    const auto r = run_virtual_instrument(sample(c.albedo, c.sigma_t), options(dir, c.d));
    expect_matches_truth(r, "albedo " + std::to_string(c.albedo) + " sigma_t " + std::to_string(c.sigma_t));
    EXPECT_NO_THROW(r.result.measurement.validate());
    EXPECT_EQ(r.result.measurement.provenance["calibration_id"], r.calibration.id);
  }
}

// The sim firmware is in the loop of both runs: each session holds the program it ran (an
// appfab.program equal to program_from_plan of the run's plan), the firmware's START and one
// EXPOSURE event per program exposure, in program order, with the step's LED set/channel, a
// trigger window as long as the exposure inside the LED's on-interval, and each frame rendered at
// the drive the firmware reported.
void expect_firmware_ran_the_program(const std::string& dir, std::uint32_t program_id) {
  const auto s = capture::Session::open(dir);
  EXPECT_TRUE(s.complete()) << dir;
  EXPECT_EQ(s.manifest()["device"]["board"], "sim") << dir;
  EXPECT_EQ(s.manifest()["device"]["uri"], "sim") << dir;
  const fw::Program p = device::load_program(dir + "/program.json");
  EXPECT_EQ(p.id, program_id);
  const capture::CapturePlan plan = s.plan();
  ASSERT_EQ(static_cast<std::size_t>(p.n_steps) + 1, plan.steps.size()) << dir;
  std::vector<std::pair<int, int>> seen;  // (step, exposure) of the firmware events, in order
  std::uint64_t ticks_per_us = 0, last_end = 0;
  std::size_t frames = 0;
  for (const auto& e : s.events()) {
    const std::string type = e.value("type", "");
    if (type == "firmware_start") {
      EXPECT_EQ(e["program_id"], program_id);
      EXPECT_EQ(e["hash"], fw::program_hash(p));
      ticks_per_us = e["ticks_per_us"];
    }
    if (type == "frame" && e["step"] != "dark") {
      EXPECT_DOUBLE_EQ(e["rendered_drive"].get<double>(), 1.0) << e.dump();
      ++frames;
    }
    if (type != "firmware_exposure") continue;
    const int step = e["step"], k = e["exposure"];
    ASSERT_LT(step, p.n_steps);
    const fw::Step& st = p.steps[step];
    EXPECT_EQ(e["program_id"], program_id);
    EXPECT_EQ(e["set"], st.set == 0 ? "reflectance" : "profile");
    EXPECT_EQ(e["channel"], st.channel);
    EXPECT_EQ(e["session_step"], plan.steps[step].name);
    const std::uint64_t t0 = e["trigger_start_tick"], t1 = e["trigger_end_tick"];
    EXPECT_EQ(t1 - t0, std::uint64_t{st.exposure_us[k]} * ticks_per_us);
    EXPECT_LE(e["led_on_tick"].get<std::uint64_t>(), t0);
    EXPECT_GE(e["led_off_tick"].get<std::uint64_t>(), t1);
    EXPECT_GE(t0, last_end);
    last_end = t1;
    seen.emplace_back(step, k);
  }
  EXPECT_GT(ticks_per_us, 0u) << dir << ": no firmware_start event";
  std::vector<std::pair<int, int>> expected;
  for (int i = 0; i < p.n_steps; ++i)
    for (int k = 0; k < p.steps[i].n_exposures; ++k) expected.emplace_back(i, k);
  EXPECT_EQ(seen, expected) << dir;
  EXPECT_EQ(frames, expected.size()) << dir;
  EXPECT_EQ(s.frame_count(), plan.frame_count()) << dir;
}

TEST(VirtualInstrument, EveryRunIsASimFirmwareCaptureOfItsProgram) {
  TempDir dir("appfab_vi_fw");
  auto o = options(dir, 10.0);
  o.profile_exposures_us = {2000, 64000};
  const auto r = run_virtual_instrument(sample(0.99, 10.0), o);
  expect_firmware_ran_the_program(r.calibration_session, 1);
  expect_firmware_ran_the_program(r.sample_session, 2);
  // The calibration program lights the reflectance LEDs only; the sample program both sets.
  const fw::Program cal = device::load_program(r.calibration_session + "/program.json");
  const fw::Program smp = device::load_program(r.sample_session + "/program.json");
  EXPECT_EQ(cal.n_steps, 5);
  EXPECT_EQ(smp.n_steps, 10);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(cal.steps[i].set, 0);
  EXPECT_EQ(smp.steps[7].set, 1);
  EXPECT_EQ(smp.steps[7].channel, 2);
  EXPECT_EQ(smp.steps[7].exposure_us[1], 64000u);
  expect_matches_truth(r, "sim firmware");
}

TEST(VirtualInstrument, MonteCarloRenderedSampleGoesThroughTheSameChain) {
  TempDir dir("appfab_vi_mc");
  const auto r = run_virtual_instrument(sample(0.99, 5.0, "mc"), options(dir, 10.0));
  expect_matches_truth(r, "mc");
}

TEST(VirtualInstrument, LedDriftIsCorrectedByThePatchesAndOnlyByThem) {
  TempDir dir("appfab_vi_drift");
  auto o = options(dir, 10.0);
  o.drift_amplitude = 0.1;
  o.profile_exposures_us = {2000, 64000};
  const auto with = run_virtual_instrument(sample(0.99, 10.0), o);
  o.measure.use_patches = false;
  const auto without = run_virtual_instrument(sample(0.99, 10.0), o);
  for (int b = 0; b < 5; ++b) {
    const double ratio = with.drift_sample_run[b] / with.drift_calibration_run[b];
    EXPECT_NEAR(with.result.measurement.bands[b].rho / with.rendered_rho[b], 1.0, 0.005);
    EXPECT_NEAR(without.result.measurement.bands[b].rho / without.rendered_rho[b], ratio, 0.005 * ratio);
    EXPECT_NEAR(with.result.drift[b], ratio, 0.002);
  }
}

TEST(VirtualInstrument, BadInputsGetClearErrors) {
  TempDir dir("appfab_vi_bad");
  auto o = options(dir, 10.0);
  o.profile_exposures_us = {2000, 64000};
  const auto r = run_virtual_instrument(sample(0.99, 10.0), o);
  const auto session = capture::Session::open(r.sample_session);
  MeasureOptions mo;
  mo.thickness_mm = 10;
  // A calibration from another device.
  Calibration other = r.calibration;
  other.device_serial = "VBENCH-0002";
  EXPECT_NE(error_of([&] { measure_session(session, other, mo); }).find("made on device 'VBENCH-0002'"),
            std::string::npos);
  // A calibration run given as a sample run, and the other way round.
  EXPECT_NE(error_of([&] {
              measure_session(capture::Session::open(r.calibration_session), r.calibration, mo);
            }).find("measure needs a sample run"),
            std::string::npos);
  // A saturated patch: a gray target so bright that the patches clip in every exposure.
  {
    TempDir d2("appfab_vi_sat");
    auto so = options(d2, 10.0);
    so.white_rate_dn_per_s = 1e9;
    const std::string e = error_of([&] { run_virtual_instrument(sample(0.99, 10.0), so); });
    EXPECT_NE(e.find("clipped in every exposure"), std::string::npos) << e;
  }
  // NaN in a sample file.
  auto j = to_json(sample(0.99, 10.0));
  j["bands"][2]["albedo"] = nullptr;
  EXPECT_NE(error_of([&] {
              virtual_sample_from_json(j, "S.json");
            }).find("'S.json': bands[2].albedo: must be a finite number"),
            std::string::npos);
  // A truncated EXR.
  const std::string m = dir.str() + "/M.json";
  export_measurement(m, r.result);
  EXPECT_NO_THROW(read_measurement(m));
  const ExrImage exr = read_exr(dir.str() + "/M.exr");
  EXPECT_EQ(exr.attribute_string("appfab.calibration_id"), r.calibration.id);
  EXPECT_EQ(exr.channel("profile.b3").data.size(), 400u * 300u);
  const std::string bytes = read_file(dir.str() + "/M.exr");
  write_file_atomic(dir.str() + "/M.exr", bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(error_of([&] { read_exr(dir.str() + "/M.exr"); }).find("M.exr"), std::string::npos);
  // A mis-sized frame (its record updated to match, as a buggy camera would deliver it) and a
  // missing frame, in copies of the session.
  const std::string sized = dir.str() + "/mis-sized", missing = dir.str() + "/missing";
  fs::copy(r.sample_session, sized, fs::copy_options::recursive);
  fs::copy(r.sample_session, missing, fs::copy_options::recursive);
  write_png16(sized + "/frames/profile_b0-1.png", Image16(10, 10, 1, 7));
  const std::string png = read_file(sized + "/frames/profile_b0-1.png");
  auto rec = nlohmann::json::parse(read_file(sized + "/frames/profile_b0-1.json"));
  rec["png_bytes"] = png.size();
  rec["png_hash"] = capture::fnv1a_hex(png);
  write_file_atomic(sized + "/frames/profile_b0-1.json", rec.dump());
  std::string e = error_of([&] { measure_session(capture::Session::open(sized), r.calibration, mo); });
  EXPECT_NE(e.find("frame profile_b0-1: frame is 10x10x1, expected 400x300x1"), std::string::npos) << e;
  fs::remove(missing + "/frames/reflectance_b2-1.json");
  e = error_of([&] { measure_session(capture::Session::open(missing), r.calibration, mo); });
  EXPECT_NE(e.find("frame reflectance_b2-1 is missing"), std::string::npos) << e;
}

}  // namespace
}  // namespace appfab::calibration
