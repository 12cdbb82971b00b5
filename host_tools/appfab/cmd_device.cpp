// appfab device info|run|dry-run|program — drive the measurement instrument (docs/protocol.md).
//   device info     --device URI [--json]
//   device dry-run  --device URI --program prog.json [--json]
//   device run      --device URI --program prog.json --events out.jsonl [--heartbeat-ms N] [--json]
//   device program  --check prog.json [--json]
// URIs: sim, sim:SOCKET, qemu, serial:/dev/ttyX, unix:SOCKET (appfab/device/transport.h).
#include <chrono>
#include <iostream>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/core/progress.h"
#include "appfab/device/device.h"
#include "appfab/device/program_json.h"
#include "appfab/device/timing_plot.h"
#include "appfab/io/atomic_file.h"
#include "cli.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

using nlohmann::json;

struct DeviceArgs {
  std::string uri = "sim";
  std::string image;
  double sim_speed = 1.0;
  std::string sim_trace;
  int timeout_ms = 2000;
  bool json = false;
};

void add_device_options(CLI::App* sub, DeviceArgs& a) {
  sub->add_option("--device", a.uri, "Device URI: sim, sim:SOCKET, qemu, serial:/dev/ttyX, unix:SOCKET")
      ->capture_default_str();
  reads(sub->add_option("--image", a.image,
                        "qemu: firmware image to boot (default: the one this build produced)"));
  sub->add_option("--sim-speed", a.sim_speed, "sim: simulated device µs per real µs")->capture_default_str();
  writes(sub->add_option("--sim-trace", a.sim_trace,
                         "sim: write the LED/trigger trace (JSON lines) to this file"));
  sub->add_option("--timeout-ms", a.timeout_ms, "Per-call timeout in ms")->capture_default_str();
  add_json_flag(sub, a.json);
}

device::Device open_device(const DeviceArgs& a) {
  device::DeviceOptions o;
  o.timeout = std::chrono::milliseconds(a.timeout_ms);
  o.transport.image = a.image;
  o.transport.sim_speed = a.sim_speed;
  o.transport.sim_trace = a.sim_trace;
  return device::Device::open(a.uri, o);
}

json info_json(const device::DeviceInfo& i) {
  json caps = json::array();
  if (i.capabilities & fw::kCapHardwareTrigger) caps.push_back("hardware_trigger");
  if (i.capabilities & fw::kCapFrameWindow) caps.push_back("frame_window");
  if (i.capabilities & fw::kCapSimulatedClock) caps.push_back("simulated_clock");
  if (i.capabilities & fw::kCapWatchdog) caps.push_back("watchdog");
  return {{"protocol_version", i.protocol_version},
          {"protocol_min_version", i.min_version},
          {"firmware_version", i.firmware_version},
          {"board", i.board},
          {"capabilities", caps},
          {"boot_nonce", i.boot_nonce},
          {"reset_cause", i.reset_cause},
          {"ticks_per_us", i.ticks_per_us},
          {"link", i.link}};
}

void register_device(CLI::App& app, Globals& globals) {
  auto* dev = app.add_subcommand("device", "Drive the measurement instrument (real, emulated or simulated)");
  dev->require_subcommand(1);

  // info
  static DeviceArgs info_args;
  auto* info = dev->add_subcommand("info", "HELLO: protocol and firmware versions, board, capabilities");
  add_device_options(info, info_args);
  info->callback([] {
    device::Device d = open_device(info_args);
    const json j = info_json(d.info());
    if (info_args.json) {
      print_json(j);
    } else {
      std::cout << "board " << d.info().board << ", firmware " << d.info().firmware_version << ", protocol v"
                << d.info().protocol_version << " (accepts v" << d.info().min_version << "), "
                << d.info().ticks_per_us << " ticks/us, via " << d.info().link << "\n";
    }
  });

  // program --check
  static std::string check_path;
  static bool check_json = false;
  auto* prog = dev->add_subcommand("program", "Validate a program file offline against the device's rules");
  reads(prog->add_option("--check", check_path, "Program JSON file (appfab.program)")->required());
  add_json_flag(prog, check_json);
  prog->callback([] {
    const fw::Program p = device::load_program(check_path);
    fw::Edge edges[fw::kMaxEdges];
    uint64_t duration = 0;
    const size_t n = fw::compute_edges(p, fw::Limits{}, edges, fw::kMaxEdges, &duration);
    if (check_json) {
      print_json({{"file", check_path},
                  {"valid", true},
                  {"program_id", p.id},
                  {"steps", p.n_steps},
                  {"edges", n},
                  {"duration_us", duration},
                  {"hash", fw::program_hash(p)}});
    } else {
      std::cout << check_path << ": valid: " << int(p.n_steps) << " steps, " << n << " edges, "
                << duration / 1e6 << " s, hash 0x" << std::hex << fw::program_hash(p) << std::dec << "\n";
    }
  });

  // dry-run
  static DeviceArgs dry_args;
  static std::string dry_program, dry_plot;
  auto* dry = dev->add_subcommand("dry-run", "Upload a program and print the device's exact edge list");
  add_device_options(dry, dry_args);
  reads(dry->add_option("--program", dry_program, "Program JSON file")->required());
  writes(
      dry->add_option("--plot", dry_plot, "Also write the timing diagram (LED lanes, trigger) as SVG here"));
  dry->callback([] {
    const fw::Program p = device::load_program(dry_program);
    device::Device d = open_device(dry_args);
    const auto up = d.upload(p);
    const device::DryRun r = d.dry_run();
    const double tpu = d.info().ticks_per_us;
    if (!dry_plot.empty())
      device::write_timing_svg(r.edges, d.info().ticks_per_us, dry_plot,
                               "program " + std::to_string(up.program_id) + " on " + d.info().board);
    if (dry_args.json) {
      json edges = json::array();
      for (const auto& e : r.edges) edges.push_back(device::edge_to_json(e));
      print_json({{"program_id", up.program_id},
                  {"hash", up.hash},
                  {"ticks_per_us", d.info().ticks_per_us},
                  {"duration_ticks", up.duration_ticks},
                  {"duration_us", up.duration_ticks / tpu},
                  {"edges", edges}});
    } else {
      for (const auto& e : r.edges) {
        std::cout << e.tick << "\t" << fw::edge_kind_name(static_cast<fw::EdgeKind>(e.kind)) << "\tset "
                  << int(e.set) << " ch " << int(e.channel) << "\tstep " << int(e.step) << " exp "
                  << int(e.exposure) << "\n";
      }
      std::cout << r.edges.size() << " edges, duration " << up.duration_ticks << " ticks ("
                << up.duration_ticks / tpu << " us), hash 0x" << std::hex << up.hash << std::dec << "\n";
    }
  });

  // run
  static DeviceArgs run_args;
  static std::string run_program, run_events;
  static int heartbeat_ms = 1000;
  auto* run = dev->add_subcommand("run", "Run a program; write one JSON event per line");
  add_device_options(run, run_args);
  reads(run->add_option("--program", run_program, "Program JSON file")->required());
  writes(run->add_option("--events", run_events, "Output: events as JSON lines")->required());
  run->add_option("--heartbeat-ms", heartbeat_ms, "Device aborts if the host is silent this long (0: off)")
      ->capture_default_str();
  run->callback([&globals] {
    require(heartbeat_ms >= 0, "heartbeat_ms", heartbeat_ms, "must be >= 0");
    const fw::Program p = device::load_program(run_program);
    device::Device d = open_device(run_args);
    d.upload(p);
    const device::DryRun plan = d.dry_run();
    d.calibrate_clock(8);
    d.arm(
        {std::chrono::microseconds(static_cast<int64_t>(heartbeat_ms) * 1000), std::chrono::microseconds(0)});
    const uint64_t start = d.start();
    size_t exposures_total = 0;
    for (uint8_t i = 0; i < p.n_steps; ++i) exposures_total += p.steps[i].n_exposures;
    Progress progress("device run", exposures_total);
    if (globals.quiet) Progress::set_global_enabled(false);
    std::vector<device::DeviceEvent> events;
    fw::RunDone done;
    const auto beat = std::chrono::milliseconds(heartbeat_ms > 0 ? std::max(1, heartbeat_ms / 4) : 250);
    // The run's own length in host time (plus slack) bounds the wait.
    const double host_us = plan.duration_ticks / (d.clock().ticks_per_ns() * 1000.0);
    const auto give_up = std::chrono::steady_clock::now() +
                         std::chrono::microseconds(static_cast<int64_t>(host_us)) +
                         std::chrono::milliseconds(run_args.timeout_ms) + std::chrono::seconds(2);
    for (bool finished = false; !finished;) {
      if (std::chrono::steady_clock::now() > give_up)
        throw Error(ErrorCode::kTimeout, "device run: no RUN_DONE from " + d.info().link +
                                             " after the program's " + std::to_string(host_us / 1e6) + " s");
      auto e = d.next_event(beat);
      if (!e) {
        if (heartbeat_ms > 0) d.heartbeat();
        continue;
      }
      if (heartbeat_ms > 0) d.heartbeat();
      events.push_back(*e);
      if (e->kind == device::DeviceEvent::Kind::kExposure) progress.advance();
      if (e->kind == device::DeviceEvent::Kind::kRunDone) {
        done = e->done;
        finished = true;
      }
    }
    progress.finish();
    d.calibrate_clock(8);  // samples after the run: the fit spans it
    const auto& clock = d.clock();
    std::ostringstream out;
    size_t n_exp = 0;
    for (const auto& e : events) {
      json j;
      if (e.kind == device::DeviceEvent::Kind::kExposure) {
        ++n_exp;
        j = device::event_to_json(e.exposure);
        j["type"] = "exposure";
        j["trigger_start_host_ns"] = clock.to_host_ns(e.exposure.trigger_start_tick);
        j["trigger_end_host_ns"] = clock.to_host_ns(e.exposure.trigger_end_tick);
        j["led_on_host_ns"] = clock.to_host_ns(e.exposure.led_on_tick);
        j["led_off_host_ns"] = clock.to_host_ns(e.exposure.led_off_tick);
      } else if (e.kind == device::DeviceEvent::Kind::kFrameWindow) {
        j = {{"type", "frame_window"},
             {"program_id", e.window.program_id},
             {"step", e.window.step},
             {"exposure", e.window.exposure},
             {"open", e.window.open != 0},
             {"tick", e.window.tick},
             {"host_ns", clock.to_host_ns(e.window.tick)}};
      } else {
        j = {{"type", "run_done"},
             {"program_id", e.done.program_id},
             {"status", fw::status_name(static_cast<fw::Status>(e.done.status))},
             {"start_tick", start},
             {"end_tick", e.done.end_tick},
             {"events", e.done.events}};
      }
      j["received_host_ns"] = e.received_ns;
      out << j.dump() << "\n";
    }
    write_file_atomic(run_events, out.str());
    const json summary = {{"events_file", run_events},
                          {"exposures", n_exp},
                          {"status", fw::status_name(static_cast<fw::Status>(done.status))},
                          {"start_tick", start},
                          {"end_tick", done.end_tick},
                          {"clock_ticks_per_ns", clock.ticks_per_ns()},
                          {"clock_uncertainty_ns", clock.uncertainty_ns()}};
    if (run_args.json) {
      print_json(summary);
    } else {
      std::cout << "run " << summary["status"].get<std::string>() << ": " << n_exp << " exposures, events in "
                << run_events << "\n";
    }
    if (done.status != 0)
      throw Error(ErrorCode::kDevice, "device run ended with " +
                                          std::string(fw::status_name(static_cast<fw::Status>(done.status))) +
                                          " (events so far written to '" + run_events + "')");
  });
}

}  // namespace
APPFAB_CLI_COMMAND(10, register_device);
}  // namespace appfab::cli
