// `appfab capture | calibrate | measure` end to end: kill -9 in the middle of a capture, detection,
// --resume, and the errors a user sees (docs/capture_validation.md §6).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "run_command.h"
#include "temp_dir.h"

namespace appfab::testing {
namespace {
namespace fs = std::filesystem;

using appfab::testing::TempDir;

std::size_t records(const std::string& session) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(session + "/frames", ec)) n += e.path().extension() == ".json";
  return n;
}

// Starts argv[0] with the arguments in a child process (no waiting).
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// Runs the capture `args` into `session` and kill -9s it once 3 frames are stored; returns the
// frames stored then (*killed: whether the kill landed before the capture ended).
std::size_t kill_mid_run(const std::vector<std::string>& args, const std::string& session, bool* killed) {
  const pid_t pid = spawn(args);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (records(session) < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  *killed = WIFSIGNALED(status);
  return records(session);
}

// `args` --resume --json completes the session: every one of `total` frames captured or kept, at
// most the one being written when it was killed lost.
void expect_resume_completes(std::vector<std::string> args, std::size_t total, std::size_t kept) {
  args.push_back("--resume");
  args.push_back("--json");
  const auto r = run_command(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_TRUE(doc["complete"].get<bool>());
  EXPECT_EQ(doc["frames_captured"].get<std::size_t>() + doc["frames_skipped"].get<std::size_t>(), total);
  EXPECT_GE(doc["frames_skipped"].get<std::size_t>(), kept - 1);
}

TEST(CaptureCli, KilledCaptureIsDetectedAndResumedThenCalibrated) {
  TempDir tmp("appfab_capture_cli");
  // A gray-target plan with many short frames, so that the kill lands mid-run.
  nlohmann::json plan = {
      {"format", "appfab.capture_plan"}, {"version", 1}, {"steps", nlohmann::json::array()}};
  for (int b = 0; b < 5; ++b) {
    plan["steps"].push_back({{"name", "reflectance_b" + std::to_string(b)},
                             {"led", {{"set", "reflectance"}, {"channel", b}, {"drive", 1.0}}},
                             {"exposures_us", {500, 1000, 2000, 4000, 8000, 16000}}});
  }
  plan["steps"].push_back({{"name", "dark"},
                           {"led", {{"set", "off"}, {"channel", 0}, {"drive", 0.0}}},
                           {"exposures_us", {500, 1000, 2000, 4000, 8000, 16000}}});
  std::ofstream(tmp / "plan.json") << plan.dump();
  const std::string session = tmp / "cal";
  const std::vector<std::string> args = {appfab(),      "capture",   "--camera",        "sim",       "--kind",
                                         "calibration", "--program", tmp / "plan.json", "--session", session};
  bool killed = false;
  const std::size_t kept = kill_mid_run(args, session, &killed);
  ASSERT_TRUE(killed) << "the capture finished before it could be killed";
  ASSERT_GE(kept, 3u);
  ASSERT_LT(kept, 36u);

  // Starting again without --resume is refused with the reason; calibrating the torso too.
  auto r = run_command(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("was interrupted"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  r = run_command({appfab(), "calibrate", "--session", session, "--out", tmp / "cal.json"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is not complete (it was interrupted"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "cal.json"));

  expect_resume_completes(args, 36, kept);

  r = run_command({appfab(), "calibrate", "--session", session, "--out", tmp / "cal.json", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["format"], "appfab.calibration");
}

TEST(CaptureCli, MeasureErrorsNameTheProblem) {
  TempDir tmp("appfab_capture_cli");
  auto r = run_command({appfab(), "measure", "--virtual", "--sample", tmp / "none.json", "--thickness-mm",
                        "10", "--out", tmp / "M.json"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("none.json"), std::string::npos) << r.err;
  std::ofstream(tmp / "nan.json") << R"({"format": "appfab.virtual_sample", "version": 1,
    "bands": [{"centre_nm": 450, "albedo": NaN, "sigma_t_per_mm": 3}]})";
  r = run_command({appfab(), "measure", "--virtual", "--sample", tmp / "nan.json", "--thickness-mm", "10",
                   "--out", tmp / "M.json"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nan.json': not valid JSON"), std::string::npos) << r.err;
  r = run_command({appfab(), "measure", "--session", tmp / "x", "--calibration", tmp / "c.json",
                   "--thickness-mm", "-2", "--out", tmp / "M.json"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--thickness-mm = '-2'"), std::string::npos) << r.err;
  // A device without --program: a missing option, a usage error (docs/conventions.md: exit 2).
  r = run_command({appfab(), "capture", "--device", "usb:0", "--session", tmp / "s"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--device 'usb:0'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "M.json"));
}

}  // namespace
}  // namespace appfab::testing

namespace appfab::testing {
namespace {

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

std::vector<nlohmann::json> read_events(const std::string& session) {
  std::vector<nlohmann::json> out;
  std::ifstream in(session + "/events.jsonl");
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  return out;
}

// A capture through the sim firmware (program uploaded, events from the device) gives the same
// calibrated mean reflectance as the virtual-LED path with the same plan, and the session's
// exposure events are the firmware's: one per program exposure, LED on over the whole window.
TEST(CaptureCli, SimFirmwareCaptureMatchesVirtualLedPath) {
  TempDir tmp("appfab_capture_cli");
  nlohmann::json prog = {
      {"format", "appfab.program"}, {"version", 1},         {"id", 77},
      {"lead_in_us", 2000},         {"step_gap_us", 30000}, {"steps", nlohmann::json::array()}};
  for (const char* set : {"reflectance", "profile"}) {
    for (int b = 0; b < 5; ++b) {
      prog["steps"].push_back({{"set", set},
                               {"channel", b},
                               {"level", 4095},
                               {"warmup_us", 2000},
                               {"gap_us", 500},
                               {"exposures_us", {1000, 4000, 16000}}});
    }
  }
  std::ofstream(tmp / "prog.json") << prog.dump();
  std::ofstream(tmp / "sample.json") << R"({"format": "appfab.virtual_sample", "version": 1, "name": "t",
    "eta": 1.41, "model": "qd", "bands": [
    {"centre_nm": 450, "albedo": 0.990, "sigma_t_per_mm": 4.0},
    {"centre_nm": 500, "albedo": 0.995, "sigma_t_per_mm": 3.5},
    {"centre_nm": 550, "albedo": 0.997, "sigma_t_per_mm": 3.0},
    {"centre_nm": 600, "albedo": 0.998, "sigma_t_per_mm": 2.6},
    {"centre_nm": 650, "albedo": 0.999, "sigma_t_per_mm": 2.2}]})";
  auto ok = [](const CommandResult& r) { ASSERT_EQ(r.exit_code, 0) << r.out << r.err; };
  // Firmware path: gray target, calibrate, sample, measure.
  ok(run_command({appfab(), "capture", "--device", "sim", "--program", tmp / "prog.json", "--kind",
                  "calibration", "--session", tmp / "fw_cal", "--seed", "3"}));
  ok(run_command({appfab(), "calibrate", "--session", tmp / "fw_cal", "--out", tmp / "fw_cal.json"}));
  ok(run_command({appfab(), "capture", "--device", "sim", "--program", tmp / "prog.json", "--sample",
                  tmp / "sample.json", "--session", tmp / "fw_s", "--seed", "4"}));
  auto fw = run_command({appfab(), "measure", "--session", tmp / "fw_s", "--calibration", tmp / "fw_cal.json",
                         "--out", tmp / "fw_m.json", "--thickness-mm", "10", "--json"});
  ok(fw);
  // Virtual-LED path with the plan the firmware session recorded.
  const auto manifest = read_json(tmp / "fw_s/session.json");
  ASSERT_TRUE(manifest.contains("plan"));
  nlohmann::json plan = manifest["plan"];
  std::ofstream(tmp / "plan.json") << plan.dump();
  ok(run_command({appfab(), "capture", "--program", tmp / "plan.json", "--kind", "calibration", "--session",
                  tmp / "v_cal", "--seed", "3"}));
  ok(run_command({appfab(), "calibrate", "--session", tmp / "v_cal", "--out", tmp / "v_cal.json"}));
  ok(run_command({appfab(), "capture", "--program", tmp / "plan.json", "--sample", tmp / "sample.json",
                  "--session", tmp / "v_s", "--seed", "4"}));
  auto v = run_command({appfab(), "measure", "--session", tmp / "v_s", "--calibration", tmp / "v_cal.json",
                        "--out", tmp / "v_m.json", "--thickness-mm", "10", "--json"});
  ok(v);
  const auto jf = nlohmann::json::parse(fw.out), jv = nlohmann::json::parse(v.out);
  ASSERT_EQ(jf["bands"].size(), 5u);
  for (int b = 0; b < 5; ++b) {
    const double rf = jf["bands"][b]["rho"], rv = jv["bands"][b]["rho"];
    EXPECT_GT(rf, 0.0);
    EXPECT_NEAR(rf / rv, 1.0, 0.01) << "band " << b;
  }
  // The session's exposure events are the firmware's.
  const auto events = read_events(tmp / "fw_s");
  std::size_t n = 0;
  std::uint64_t last = 0;
  bool saw_start = false;
  for (const auto& e : events) {
    if (e.value("type", "") == "firmware_start") saw_start = true;
    if (e.value("type", "") != "firmware_exposure") continue;
    EXPECT_EQ(e["program_id"], 77);
    const std::uint64_t t0 = e["trigger_start_tick"], t1 = e["trigger_end_tick"];
    const std::uint64_t on = e["led_on_tick"], off = e["led_off_tick"];
    EXPECT_LE(on, t0);
    EXPECT_GE(off, t1);
    EXPECT_GE(t0, last);
    last = t1;
    const int step = e["step"], k = e["exposure"];
    EXPECT_EQ(e["set"], step < 5 ? "reflectance" : "profile");
    EXPECT_EQ(e["channel"], step % 5);
    EXPECT_EQ(t1 - t0, static_cast<std::uint64_t>(prog["steps"][step]["exposures_us"][k]));
    ++n;
  }
  EXPECT_TRUE(saw_start);
  EXPECT_EQ(n, 30u);
  EXPECT_EQ(read_json(tmp / "fw_s/session.json")["device"]["uri"], "sim");
}

// ---- interruptions of captures through the sim firmware (--device sim) --------------------------

// A gray-target program with many short exposures (5 steps × 8), so that interruptions land mid-run.
std::string write_long_program(const TempDir& tmp) {
  nlohmann::json prog = {
      {"format", "appfab.program"}, {"version", 1},         {"id", 9},
      {"lead_in_us", 2000},         {"step_gap_us", 30000}, {"steps", nlohmann::json::array()}};
  for (int b = 0; b < 5; ++b) {
    prog["steps"].push_back({{"set", "reflectance"},
                             {"channel", b},
                             {"level", 4095},
                             {"warmup_us", 2000},
                             {"gap_us", 500},
                             {"exposures_us", {500, 700, 1000, 1400, 2000, 2800, 4000, 5600}}});
  }
  const std::string path = tmp / "long_program.json";
  std::ofstream(path) << prog.dump();
  return path;
}

std::map<std::string, std::string> frame_hashes(const std::string& session) {
  std::map<std::string, std::string> h;
  for (const auto& e : fs::directory_iterator(session + "/frames")) {
    if (e.path().extension() != ".json") continue;
    const auto r = read_json(e.path().string());
    h[r["step"].get<std::string>() + "-" + std::to_string(r["index"].get<int>())] = r["png_hash"];
  }
  return h;
}

std::vector<std::string> sim_capture_args(const std::string& device, const std::string& program,
                                          const std::string& session) {
  return {appfab(), "capture",     "--device",  device,  "--program", program,
          "--kind", "calibration", "--session", session, "--seed",    "5"};
}

// The uninterrupted run every interrupted + resumed one must equal, and its calibration.
std::map<std::string, std::string> reference_run(const TempDir& tmp, const std::string& program,
                                                 nlohmann::json* calibration) {
  const std::string ref = tmp / "ref";
  auto r = run_command(sim_capture_args("sim", program, ref));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_command({appfab(), "calibrate", "--session", ref, "--out", tmp / "ref_cal.json", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  *calibration = nlohmann::json::parse(r.out)["bands"];
  return frame_hashes(ref);
}

void expect_same_as_reference(const TempDir& tmp, const std::string& session,
                              const std::map<std::string, std::string>& ref_hashes,
                              const nlohmann::json& ref_bands) {
  EXPECT_EQ(read_json(session + "/session.json")["state"], "complete");
  EXPECT_EQ(frame_hashes(session), ref_hashes) << "frames of " << session;
  auto r = run_command({appfab(), "calibrate", "--session", session, "--out", tmp / "x_cal.json", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["bands"], ref_bands);  // the same frames: the same L_c
}

TEST(CaptureCli, KilledSimFirmwareCaptureResumesToTheUninterruptedResult) {
  TempDir tmp("appfab_capture_cli");
  const std::string program = write_long_program(tmp);
  nlohmann::json ref_bands;
  const auto ref = reference_run(tmp, program, &ref_bands);
  ASSERT_EQ(ref.size(), 48u);  // 40 lit frames + 8 darks
  const std::string session = tmp / "killed";
  const auto args = sim_capture_args("sim", program, session);
  bool killed = false;
  const std::size_t kept = kill_mid_run(args, session, &killed);
  ASSERT_TRUE(killed) << "the capture finished before it could be killed";
  ASSERT_LT(kept, 48u);
  auto r = run_command(args);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("was interrupted"), std::string::npos) << r.err;
  expect_resume_completes(args, 48, kept);
  expect_same_as_reference(tmp, session, ref, ref_bands);
}

// The instrument loses power when step 2's LED lights (appfab_fw_sim --unplug-at-step 2): the
// capture fails naming that step, keeps what it stored, and resumes on the re-plugged instrument.
TEST(CaptureCli, UnpluggedSimFirmwareIsNamedAndTheSessionResumes) {
  TempDir tmp("appfab_capture_cli");
  const std::string program = write_long_program(tmp);
  nlohmann::json ref_bands;
  const auto ref = reference_run(tmp, program, &ref_bands);
  auto start_sim = [&](const std::string& sock, const std::vector<std::string>& extra) {
    std::vector<std::string> a = {bin_path("appfab_fw_sim"), "--socket", sock, "--once", "--speed", "4"};
    a.insert(a.end(), extra.begin(), extra.end());
    return spawn(a);
  };
  const std::string session = tmp / "unplugged";
  const pid_t sim = start_sim(tmp / "a.sock", {"--unplug-at-step", "2"});
  auto r = run_command(sim_capture_args("sim:" + tmp / "a.sock", program, session));
  int status = 0;
  ::waitpid(sim, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << "the sim did not lose power";
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("interrupted in step 2 (reflectance_b2) with 16 of 48 frames stored"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("device gone"), std::string::npos) << r.err;
  EXPECT_EQ(records(session), 16u);
  EXPECT_EQ(read_json(session + "/session.json")["interruptions"].size(), 1u);
  // Starting over is refused with the reason; --resume on the re-plugged instrument completes.
  r = run_command(sim_capture_args("sim", program, session));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("was interrupted (16 of 48 frames; in step 2 (reflectance_b2): device gone"),
            std::string::npos)
      << r.err;
  const pid_t sim2 = start_sim(tmp / "b.sock", {});
  auto resume = sim_capture_args("sim:" + tmp / "b.sock", program, session);
  resume.push_back("--resume");
  r = run_command(resume);
  ::waitpid(sim2, &status, 0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_same_as_reference(tmp, session, ref, ref_bands);
}

}  // namespace
}  // namespace appfab::testing
