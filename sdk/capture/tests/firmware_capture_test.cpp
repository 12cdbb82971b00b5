// Captures through the sim firmware (capture/firmware_capture.h): programs from plans and back, and
// the interruptions a session must survive — the device unplugged mid-run and a full disk — each
// followed by a resume that ends with exactly the frames of an uninterrupted run.
#include "appfab/capture/firmware_capture.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "../../camera/tests/half_geometry.h"
#include "appfab/camera/virtual_camera.h"
#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "temp_dir.h"

namespace appfab::capture {
namespace {
namespace fs = std::filesystem;

using appfab::testing::TempDir;

// appfab_fw_sim listening on `socket` (the instrument plugged in); optionally losing power when
// the LED of program step `unplug_at_step` lights.
class SimProcess {
 public:
  explicit SimProcess(const std::string& socket, int unplug_at_step = -1) {
    const std::string bin = device::executable_dir() + "/appfab_fw_sim";
    std::vector<std::string> args = {bin, "--socket", socket, "--speed", "200", "--once"};
    if (unplug_at_step >= 0) {
      args.push_back("--unplug-at-step");
      args.push_back(std::to_string(unplug_at_step));
    }
    pid_ = ::fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~SimProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  // Exit status once it ended by itself (waits at most 5 s); -1 if it is still running.
  int exit_status() {
    if (pid_ <= 0) return -1;
    for (int i = 0; i < 500; ++i) {
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      ::usleep(10000);
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

camera::DeviceGeometry small_geometry() { return camera::testing::half_resolution_geometry(); }

// The virtual bench camera rendering what the firmware reports (a fresh one per capture, as a
// new `appfab capture` process would have).
struct Bench {
  camera::LedState lit;
  camera::VirtualBenchCamera cam;
  Bench() : cam(small_geometry(), scene(), options(), [this](std::int64_t) { return lit; }) {}
  static camera::VirtualScene scene() {
    camera::VirtualScene s;
    s.observed_reflectance = std::vector<double>(5, 0.3);
    for (int b = 0; b < 5; ++b) s.profile.push_back([](double r) { return 0.05 * std::exp(-2 * r) / r; });
    return s;
  }
  static camera::VirtualCameraOptions options() {
    camera::VirtualCameraOptions o;
    o.white_rate_dn_per_s = std::vector<double>(5, 2e5);
    o.led_drift = std::vector<double>(5, 1.0);
    o.seed = 7;
    return o;
  }
  std::function<void(const camera::LedState&)> sink() {
    return [this](const camera::LedState& s) { lit = s; };
  }
};

const fw::Program& program() {
  static const fw::Program p = [] {
    ProgramTiming t;
    t.id = 42;
    return program_from_plan(standard_plan(2, {1000, 4000}, {4000, 16000}), t);
  }();
  return p;
}

SessionInfo info() {
  SessionInfo i;
  i.plan = plan_from_program(program(), "test program");
  i.geometry = small_geometry();
  i.device = {{"uri", "sim"}, {"serial", "VBENCH-0001"}};
  return i;
}

std::map<std::string, std::string> frame_hashes(const Session& s) {
  std::map<std::string, std::string> h;
  for (const auto& step : s.plan().steps) {
    for (std::size_t k = 0; k < step.exposures_us.size(); ++k) {
      const int i = static_cast<int>(k);
      if (s.has_frame(step.name, i)) h[step.name + "-" + std::to_string(k)] = s.record(step.name, i).png_hash;
    }
  }
  return h;
}

// An uninterrupted capture: the frames every interrupted + resumed one must end with.
std::map<std::string, std::string> reference(const TempDir& tmp) {
  SimProcess sim(tmp / "ref.sock");
  device::Device dev = device::Device::open("sim:" + tmp / "ref.sock");
  Bench bench;
  Session s = Session::create(tmp / "ref", info());
  const auto sum = run_firmware_capture(s, bench.cam, dev, program(), bench.sink());
  EXPECT_TRUE(sum.complete);
  EXPECT_EQ(sum.frames_captured, 11u);  // 4 steps × 2 exposures + 3 darks
  return frame_hashes(s);
}

// Resumes `dir` on a fresh instrument; its frames must then be exactly the reference's.
void resume_and_compare(const TempDir& tmp, const std::string& dir, const std::string& sock,
                        const std::map<std::string, std::string>& ref, std::size_t stored) {
  SimProcess sim(sock);
  device::Device dev = device::Device::open("sim:" + sock);
  Bench bench;
  Session s = Session::resume(dir);
  const auto sum = run_firmware_capture(s, bench.cam, dev, program(), bench.sink());
  EXPECT_TRUE(sum.complete);
  EXPECT_EQ(sum.frames_skipped, stored);
  EXPECT_EQ(sum.frames_captured, 11u - stored);
  EXPECT_TRUE(Session::open(dir).complete());
  EXPECT_EQ(frame_hashes(Session::open(dir)), ref) << dir;
  (void)tmp;
}

// Everything stored is intact: no temporaries, every listed frame equals the reference's, every
// event line parses.
void expect_intact(const std::string& dir, const std::map<std::string, std::string>& ref) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  const Session s = Session::open(dir);
  EXPECT_TRUE(s.interrupted()) << dir;
  EXPECT_FALSE(s.complete()) << dir;
  for (const auto& [name, hash] : frame_hashes(s)) {
    EXPECT_EQ(hash, ref.at(name)) << name;
    const auto dash = name.rfind('-');
    EXPECT_NO_THROW(s.read_frame(name.substr(0, dash), std::stoi(name.substr(dash + 1)))) << name;
  }
  EXPECT_NO_THROW(s.events());
  std::string text = read_file(dir + "/events.jsonl");
  EXPECT_TRUE(text.empty() || text.back() == '\n') << "a torn event line was left in " << dir;
}

TEST(FirmwareCapture, ProgramFromPlanAndBack) {
  const CapturePlan plan = standard_plan(3, {500, 2000}, {1000, 64000});
  const fw::Program p = program_from_plan(plan);
  EXPECT_EQ(p.n_steps, 6);
  EXPECT_EQ(p.steps[4].set, 1);
  EXPECT_EQ(p.steps[4].channel, 1);
  EXPECT_EQ(p.steps[4].level, 4095);
  EXPECT_EQ(p.steps[4].exposure_us[1], 64000u);
  const CapturePlan back = plan_from_program(p, "p");
  ASSERT_EQ(back.steps.size(), plan.steps.size());
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    EXPECT_EQ(back.steps[i].name, plan.steps[i].name);
    EXPECT_EQ(back.steps[i].led, plan.steps[i].led);
    EXPECT_EQ(back.steps[i].exposures_us, plan.steps[i].exposures_us);
  }
  // What a program cannot express is refused, naming the step.
  CapturePlan frac = plan;
  frac.steps[1].exposures_us[0] = 500.5;
  try {
    program_from_plan(frac);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("steps[1] (reflectance_b1): exposure 500.5"), std::string::npos)
        << e.what();
  }
  CapturePlan no_dark = plan;
  no_dark.steps.pop_back();
  EXPECT_THROW(program_from_plan(no_dark), Error);
  fw::Program twice = p;
  twice.steps[1] = twice.steps[0];
  EXPECT_THROW(plan_from_program(twice, "twice"), Error);
}

TEST(FirmwareCapture, UnpluggedDeviceInterruptsNamingTheStepAndResumeCompletes) {
  TempDir tmp("appfab_fwcap");
  const auto ref = reference(tmp);
  ASSERT_EQ(ref.size(), 11u);
  const std::string dir = tmp / "s";
  {
    SimProcess sim(tmp / "a.sock", 2);  // power goes when step 2 (profile_b0) lights
    device::Device dev = device::Device::open("sim:" + tmp / "a.sock");
    Bench bench;
    Session s = Session::create(dir, info());
    try {
      run_firmware_capture(s, bench.cam, dev, program(), bench.sink());
      FAIL() << "the capture survived the unplugged device";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(e.code(), ErrorCode::kDevice) << m;
      EXPECT_NE(m.find("interrupted in step 2 (profile_b0) with 4 of 11 frames stored"), std::string::npos)
          << m;
      EXPECT_NE(m.find("device gone"), std::string::npos) << m;
      EXPECT_NE(m.find("--resume"), std::string::npos) << m;
    }
    EXPECT_EQ(sim.exit_status(), 3);
  }
  expect_intact(dir, ref);
  const Session s = Session::open(dir);
  EXPECT_EQ(s.frame_count(), 4u);
  EXPECT_NE(s.last_interruption().find("in step 2 (profile_b0): device gone"), std::string::npos)
      << s.last_interruption();
  EXPECT_EQ(s.events().back()["type"], "interrupted");
  resume_and_compare(tmp, dir, tmp / "b.sock", ref, 4);
}

TEST(FirmwareCapture, FullDiskInterruptsCleanlyAndResumesOnceThereIsSpace) {
  TempDir tmp("appfab_fwcap");
  const auto ref = reference(tmp);
  // What the capture writes after the session exists: frames, records, events, the program.
  std::uint64_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(tmp / "ref"))
    if (e.is_regular_file() && e.path().filename() != "session.json") total += e.file_size();
  int case_no = 0;
  for (double fraction : {0.1, 0.45, 0.8, 0.97}) {
    const std::string dir = tmp / ("full" + std::to_string(case_no++));
    std::size_t stored = 0;
    {
      SimProcess sim(dir + ".sock");
      device::Device dev = device::Device::open("sim:" + dir + ".sock");
      Bench bench;
      Session s = Session::create(dir, info());
      set_disk_budget_for_testing(static_cast<std::uint64_t>(fraction * static_cast<double>(total)));
      try {
        run_firmware_capture(s, bench.cam, dev, program(), bench.sink());
        ADD_FAILURE() << "the capture fitted into " << fraction << " of the space it needs";
      } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_EQ(e.code(), ErrorCode::kIo) << m;
        EXPECT_NE(m.find("No space left on device"), std::string::npos) << m;
        EXPECT_NE(m.find("interrupted "), std::string::npos) << m;
        EXPECT_NE(m.find("--resume"), std::string::npos) << m;
      }
      set_disk_budget_for_testing(std::nullopt);
      stored = s.frame_count();
    }
    expect_intact(dir, ref);
    EXPECT_EQ(Session::open(dir).frame_count(), stored);
    resume_and_compare(tmp, dir, dir + ".sock2", ref, stored);
  }
}

}  // namespace
}  // namespace appfab::capture
