// appfab capture / appfab calibrate — record an instrument run into a session folder, and turn a
// gray-target run into a calibration file (spec §3.4, eq. 3.5).
#include <algorithm>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "appfab/calibration/pipeline.h"
#include "appfab/calibration/virtual_instrument.h"
#include "appfab/camera/virtual_camera.h"
#include "appfab/capture/firmware_capture.h"
#include "appfab/capture/replay_camera.h"
#include "appfab/capture/runner.h"
#include "appfab/core/error.h"
#include "appfab/core/progress.h"
#include "appfab/device/device.h"
#include "appfab/device/program_json.h"
#include "capture_common.h"
#include "cli.h"
#include "numbers.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

struct CaptureArgs {
  std::string device = "virtual", camera = "sim", program, session, geometry, sample, kind = "sample";
  std::string thickness = "10";
  std::uint64_t seed = 1;
  double drift = 0.05, gray = 0.5, sim_speed = 4.0;
  bool resume = false, json = false;
};

void run_capture_command(const CaptureArgs& a) {
  const bool firmware = a.device != "virtual";
  const camera::DeviceGeometry g =
      a.geometry.empty() ? camera::default_device_geometry() : camera::load_device_geometry(a.geometry);
  std::optional<device::Device> dev;
  fw::Program program{};
  if (firmware) {
    if (a.camera != "sim")
      throw Error(ErrorCode::kUnsupported,
                  "--device '" + a.device + "' drives only --camera sim in this build");
    if (a.program.empty()) usage_error("--device '" + a.device + "' needs --program P.json (appfab.program)");
    program = device::load_program(a.program);
    device::DeviceOptions dopt;
    dopt.transport.sim_speed = a.sim_speed;
    dev.emplace(device::Device::open(a.device, dopt));
  }
  const capture::CapturePlan plan = firmware ? capture::plan_from_program(program, a.program)
                                    : a.program.empty()
                                        ? capture::standard_plan(g.band_count(), {500, 2000, 8000, 32000},
                                                                 {1000, 8000, 64000, 512000, 4096000})
                                        : capture::read_plan(a.program);
  camera::LedState fw_lit;  // the firmware path's LED state for the frame being rendered
  // The camera and, for the virtual bench, its scene.
  std::unique_ptr<camera::Camera> cam;
  std::unique_ptr<capture::VirtualLeds> leds;
  camera::VirtualBenchCamera* vcam = nullptr;
  if (a.camera == "sim") {
    camera::VirtualScene scene;
    if (a.kind == "calibration") {
      scene.name = "gray target";
      scene.gray_target = true;
      scene.observed_reflectance = std::vector<double>(static_cast<std::size_t>(g.band_count()), a.gray);
    } else {
      if (a.sample.empty()) usage_error("--camera sim needs --sample S.json (or --kind calibration)");
      scene = calibration::make_virtual_scene(calibration::read_virtual_sample(a.sample), g,
                                              parse_thickness_mm(a.thickness));
    }
    camera::VirtualCameraOptions co;
    co.white_rate_dn_per_s = std::vector<double>(static_cast<std::size_t>(g.band_count()), 2e5);
    co.led_drift = camera::random_led_drift(g.band_count(), a.drift, a.seed);
    co.seed = a.seed;
    camera::LedStateSource source = [&leds](std::int64_t t) { return leds->state_at(t); };
    if (firmware) source = [&fw_lit](std::int64_t) { return fw_lit; };
    auto v = std::make_unique<camera::VirtualBenchCamera>(g, scene, co, source);
    vcam = v.get();
    leds = std::make_unique<capture::VirtualLeds>([vcam] { return vcam->now_ns(); }, co.serial);
    cam = std::move(v);
  } else if (a.camera.rfind("replay:", 0) == 0) {
    auto r = std::make_unique<capture::ReplayCamera>(a.camera.substr(7));
    leds = std::make_unique<capture::VirtualLeds>([] { return std::int64_t{0}; }, r->serial());
    cam = std::move(r);
  } else if (a.camera.rfind("v4l2:", 0) == 0) {
    throw Error(ErrorCode::kUnsupported,
                "--camera '" + a.camera +
                    "': a V4L2 camera needs the LEDs of a firmware-driven instrument, which "
                    "`appfab capture` does not drive yet (the camera itself: camera/v4l2_camera.h)");
  } else {
    throw Error(ErrorCode::kUnsupported,
                "--camera '" + a.camera + "': use sim, replay:DIR or v4l2:/dev/videoN");
  }
  std::unique_ptr<capture::Session> session;
  if (a.resume) {
    session = std::make_unique<capture::Session>(capture::Session::resume(a.session));
    for (const auto& n : session->recovery_notes()) std::cerr << "appfab: resume: " << n << "\n";
    if (session->plan().hash() != plan.hash()) {
      throw Error(ErrorCode::kInvalidArgument,
                  "--resume: the program differs from the one session '" + a.session + "' was started with");
    }
  } else {
    const std::string manifest = a.session + "/session.json";
    if (std::ifstream(manifest).good()) {
      const auto existing = capture::Session::open(a.session);
      throw Error(
          ErrorCode::kInvalidArgument,
          "session '" + a.session + "' exists" +
              (existing.interrupted()
                   ? " and was interrupted (" + std::to_string(existing.frame_count()) + " of " +
                         std::to_string(existing.plan().frame_count()) + " frames" +
                         (existing.last_interruption().empty() ? "" : "; " + existing.last_interruption()) +
                         "): rerun with --resume"
                   : (existing.complete() ? " and is complete" : "")));
    }
    capture::SessionInfo info;
    info.kind = a.kind;
    info.plan = plan;
    info.geometry = g;
    info.device =
        firmware ? capture::describe_firmware_device(*dev, a.device, cam->info().serial) : leds->describe();
    const auto ci = cam->info();
    info.camera = {
        {"name", ci.name}, {"driver", ci.driver}, {"serial", ci.serial}, {"bit_depth", ci.bit_depth}};
    session = std::make_unique<capture::Session>(capture::Session::create(a.session, info));
  }
  capture::CaptureSummary sum;
  if (firmware) {
    sum = capture::run_firmware_capture(*session, *vcam, *dev, program,
                                        [&fw_lit](const camera::LedState& s) { fw_lit = s; });
  } else {
    sum = capture::run_capture(*session, *cam, *leds);
  }
  nlohmann::json doc = {{"session", a.session},
                        {"frames_captured", sum.frames_captured},
                        {"frames_skipped", sum.frames_skipped},
                        {"complete", sum.complete}};
  if (a.json) {
    print_json(doc);
  } else {
    std::cout << "session " << a.session << ": " << sum.frames_captured << " frames captured, "
              << sum.frames_skipped << " already there, " << (sum.complete ? "complete" : "incomplete")
              << "\n";
  }
}

void register_capture(CLI::App& app, Globals&) {
  static CaptureArgs a;
  auto* sub =
      app.add_subcommand("capture", "Record an instrument run (frames + events) into a session folder");
  sub->add_option("--device", a.device,
                  "Instrument URI: 'virtual' (the virtual bench LEDs) or a firmware URI such as 'sim' "
                  "(runs --program P.json, an appfab.program, on the firmware)")
      ->capture_default_str();
  sub->add_option("--sim-speed", a.sim_speed, "sim firmware: device time per real time (> 0)")
      ->capture_default_str();
  reads(sub->add_option("--camera", a.camera,
                        "Camera: sim | replay:DIR (v4l2:/dev/videoN needs a firmware device)"),
        [](const std::string& v) {
          return v.rfind("replay:", 0) == 0 ? std::vector<std::string>{v.substr(7)}
                                            : std::vector<std::string>{};
        })
      ->capture_default_str();
  reads(sub->add_option("--program", a.program,
                        "Capture plan (appfab.capture_plan JSON); default: the standard plan"));
  writes(sub->add_option("--session", a.session, "Session folder")->required());
  sub->add_option("--kind", a.kind, "sample | calibration (gray target)")
      ->check(CLI::IsMember({"sample", "calibration"}));
  reads(sub->add_option("--geometry", a.geometry, "Device geometry JSON (default data/device/default.json)"));
  reads(sub->add_option("--sample", a.sample, "Virtual sample (appfab.virtual_sample) seen by --camera sim"));
  sub->add_option("--thickness-mm", a.thickness, "Virtual sample thickness in mm, or inf");
  sub->add_option("--seed", a.seed, "Virtual bench seed (noise, LED drift)");
  sub->add_option("--drift", a.drift, "Virtual LED drift amplitude (fraction)");
  sub->add_option("--gray-reflectance", a.gray, "Virtual gray target reflectance");
  sub->add_flag("--resume", a.resume, "Continue an interrupted session");
  add_json_flag(sub, a.json);
  sub->callback([] { run_capture_command(a); });
}

struct CalibrateArgs {
  std::string session, out, target = "0.5", target_name = "gray target";
  bool json = false;
};

void register_calibrate(CLI::App& app, Globals&) {
  static CalibrateArgs a;
  auto* sub = app.add_subcommand("calibrate", "Gray-target session -> calibration file (eq. 3.5)");
  reads_folder(sub->add_option("--session", a.session, "Session folder of the gray-target run")->required());
  writes(sub->add_option("--out", a.out, "Calibration file to write")->required());
  sub->add_option("--target-reflectance", a.target,
                  "Reported reflectance of the gray target: one value or one per band")
      ->capture_default_str();
  sub->add_option("--target-name", a.target_name, "Name of the gray target");
  add_json_flag(sub, a.json);
  sub->callback([] {
    const auto s = capture::Session::open(a.session);
    const auto rho_c = parse_per_band(a.target, s.geometry().band_count(), "--target-reflectance");
    const auto c = calibration::calibrate_session(s, rho_c, a.target_name);
    calibration::write_calibration(a.out, c);
    if (a.json) {
      print_json(calibration::to_json(c));
    } else {
      std::cout << "calibration " << c.id << " (device " << c.device_serial << ", geometry "
                << c.geometry_hash << ") -> " << a.out << "\n";
      for (const auto& b : c.bands) {
        std::cout << "  " << b.centre_nm << " nm: L_c = " << b.gray_rate_dn_per_s << " DN/s\n";
      }
    }
  });
}

}  // namespace
APPFAB_CLI_COMMAND(50, register_capture);
APPFAB_CLI_COMMAND(51, register_calibrate);
}  // namespace appfab::cli
