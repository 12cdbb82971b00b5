// Device against the virtual instrument (bin/appfab_fw_sim) and against scripted fake devices on a
// socketpair (timeouts, link loss, CRC failure, version mismatch). Golden frames on the SDK side.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/device/device.h"
#include "golden_frames.h"
#include "temp_dir.h"

namespace appfab::device {
namespace {

using namespace std::chrono_literals;

fw::Program hdr_program() {
  fw::Program p;
  p.id = 5;
  p.lead_in_us = 2000;
  p.step_gap_us = 3000;
  p.n_steps = 2;
  for (uint8_t i = 0; i < 2; ++i) {
    fw::Step& s = p.steps[i];
    s.set = i;
    s.channel = static_cast<uint8_t>(2 + i);
    s.level = 1500;
    s.warmup_us = 1000;
    s.gap_us = 200;
    s.n_exposures = 3;
    s.exposure_us[0] = 300;
    s.exposure_us[1] = 1200;
    s.exposure_us[2] = 4800;
  }
  return p;
}

TEST(GoldenFrames, SdkBuildOfTheCodecMatches) {
  uint8_t buf[fw::kMaxEncodedFrame];
  const auto& p = fw::golden::kGoldenPingPayload;
  const size_t n = fw::encode_frame(fw::golden::kGoldenPingType, fw::golden::kGoldenPingSeq, p.data(),
                                    p.size(), buf, sizeof buf);
  EXPECT_EQ(std::vector<uint8_t>(buf, buf + n), fw::golden::kGoldenPing);
  const auto& e = fw::golden::kGoldenErrorPayload;
  const size_t m = fw::encode_frame(fw::golden::kGoldenErrorType, fw::golden::kGoldenErrorSeq, e.data(),
                                    e.size(), buf, sizeof buf);
  EXPECT_EQ(std::vector<uint8_t>(buf, buf + m), fw::golden::kGoldenError);
}

TEST(DeviceSim, HelloRunAndEventsMatchTheDryRun) {
  DeviceOptions o;
  o.transport.sim_speed = 10;  // 10 device µs per real µs
  Device d = Device::open("sim", o);
  EXPECT_EQ(d.info().board, "sim");
  EXPECT_EQ(d.info().protocol_version, fw::kProtocolVersion);
  EXPECT_EQ(d.info().firmware_version, "0.1.0");
  EXPECT_TRUE(d.info().capabilities & fw::kCapSimulatedClock);

  const auto up = d.upload(hdr_program());
  EXPECT_EQ(up.hash, fw::program_hash(hdr_program()));
  const DryRun dry = d.dry_run();
  ASSERT_EQ(dry.edges.size(), 16u);
  EXPECT_EQ(dry.duration_ticks, up.duration_ticks);
  d.calibrate_clock(4);
  EXPECT_NEAR(d.clock().ticks_per_ns(), 10e-3, 2e-3);

  d.arm({std::chrono::microseconds(2'000'000), std::chrono::microseconds(0)});
  const uint64_t start = d.start();
  std::vector<fw::EventRecord> events;
  bool done = false;
  while (!done) {
    auto e = d.next_event(2s);
    ASSERT_TRUE(e) << "no event within 2 s";
    if (e->kind == DeviceEvent::Kind::kExposure) events.push_back(e->exposure);
    if (e->kind == DeviceEvent::Kind::kRunDone) {
      EXPECT_EQ(e->done.status, 0);
      done = true;
    }
  }
  ASSERT_EQ(events.size(), 6u);
  // Rebuild the LED timeline both ways: identical intervals.
  const auto from_dry = LedTimeline::from_edges(dry.edges, start);
  const auto from_events = LedTimeline::from_events(events);
  ASSERT_EQ(from_dry.intervals().size(), 2u);
  ASSERT_EQ(from_events.intervals().size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(from_dry.intervals()[i].on_tick, from_events.intervals()[i].on_tick);
    EXPECT_EQ(from_dry.intervals()[i].off_tick, from_events.intervals()[i].off_tick);
  }
  // Step 0's LED (reflectance, channel 2) is on from start+2000 for 1000 + 300+200+1200+200+4800 µs.
  EXPECT_EQ(from_dry.on_ticks(0, 2, 0, ~0ull), 7700u);
  EXPECT_EQ(from_dry.intervals()[0].on_tick, start + 2000);
  for (const auto& ev : events) {
    for (const auto& edge : dry.edges) {
      if (edge.step == ev.step && edge.exposure == ev.exposure &&
          edge.kind == static_cast<uint8_t>(fw::EdgeKind::kTriggerStart)) {
        EXPECT_EQ(ev.trigger_start_tick, start + edge.tick);
      }
    }
  }
  const auto st = d.status();
  EXPECT_EQ(st.state, fw::State::kDone);
  EXPECT_EQ(st.led_mask, 0);
}

// The sim's socket folder is removed once connected, so a host process killed with -9 while it talks
// to the sim leaves no folder in the temporary directory.
TEST(DeviceSim, LeavesNoSocketFolderBehindOnceConnected) {
  const testing::TempDir dir("sim_tmpdir");
  const std::string tmp = dir.str();
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  ::setenv("TMPDIR", tmp.c_str(), 1);
  {
    auto t = open_transport("sim", TransportOptions{});
    EXPECT_TRUE(std::filesystem::is_empty(tmp)) << std::filesystem::directory_iterator(tmp)->path();
    Device d = Device::open("sim", DeviceOptions{});
    EXPECT_EQ(d.info().board, "sim");
    EXPECT_TRUE(std::filesystem::is_empty(tmp));
  }
  if (old)
    ::setenv("TMPDIR", saved.c_str(), 1);
  else
    ::unsetenv("TMPDIR");
}

TEST(DeviceSim, DeviceErrorsCarryCodeAndDetail) {
  Device d = Device::open("sim");
  fw::Program p = hdr_program();
  p.steps[1].exposure_us[2] = 1;
  try {
    d.upload(p);
    FAIL() << "upload accepted an invalid program";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kDevice);
    EXPECT_NE(std::string(e.what()).find("upload_program: exposure_out_of_range (code 16, detail 513)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(d.last_device_error().code, static_cast<uint16_t>(fw::Status::kExposureOutOfRange));
  EXPECT_THROW(d.start(), Error);
  // The link is still good.
  EXPECT_EQ(d.status().state, fw::State::kIdle);
}

TEST(DeviceSim, AttachesToARunningSimAndSeesItsTrace) {
  const std::string dir = ::testing::TempDir();
  const std::string sock = dir + "/appfab_sim_attach.sock", trace = dir + "/appfab_sim_trace.jsonl";
  const std::string bin = executable_dir() + "/appfab_fw_sim";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(bin.c_str(), bin.c_str(), "--socket", sock.c_str(), "--trace", trace.c_str(), "--speed", "10",
          "--once", static_cast<char*>(nullptr));
    _exit(127);
  }
  {
    Device d = Device::open("sim:" + sock);
    EXPECT_EQ(d.info().board, "sim");
    d.upload(hdr_program());
    d.arm();
    const uint64_t start = d.start();
    for (;;) {
      auto e = d.next_event(2s);
      ASSERT_TRUE(e);
      if (e->kind == DeviceEvent::Kind::kRunDone) break;
    }
    // The trace has the LED-on of step 0 at its dry-run tick.
    const auto dry = d.dry_run();
    std::ifstream in(trace);
    std::string line, want = "{\"tick\":" + std::to_string(start + dry.edges[0].tick) +
                             ",\"set\":0,\"channel\":2,\"level\":1500}";
    bool found = false;
    while (std::getline(in, line)) found = found || line == want;
    EXPECT_TRUE(found) << want;
  }
  int status = 0;
  waitpid(pid, &status, 0);  // --once: the sim exits when we disconnect
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

// A scripted fake device on a socketpair.
struct Fake {
  int host_fd = -1, dev_fd = -1;
  Fake() {
    int sv[2];
    EXPECT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
    host_fd = sv[0];
    dev_fd = sv[1];
  }
  ~Fake() {
    if (dev_fd >= 0) close(dev_fd);
  }
  // Waits for one request frame and answers with `reply` bytes (built by the caller from its seq).
  template <class F>
  std::thread serve(F make_reply) {
    return std::thread([this, make_reply] {
      fw::FrameDecoder dec;
      uint8_t b;
      while (read(dev_fd, &b, 1) == 1) {
        if (dec.push(b) == fw::FrameStatus::kFrame) {
          const std::vector<uint8_t> r = make_reply(dec.header());
          if (!r.empty() && write(dev_fd, r.data(), r.size()) < 0) return;
          return;
        }
      }
    });
  }
};

std::vector<uint8_t> frame(uint8_t type, uint16_t seq, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> out(fw::kMaxEncodedFrame);
  out.resize(fw::encode_frame(type, seq, payload.data(), payload.size(), out.data(), out.size()));
  return out;
}

ErrorCode code_of(const std::function<void()>& f, std::string* msg) {
  try {
    f();
  } catch (const Error& e) {
    *msg = e.what();
    return e.code();
  }
  return ErrorCode::kInternal;
}

TEST(DeviceLink, NoReplyIsATimeout) {
  Fake f;
  DeviceOptions o;
  o.timeout = 100ms;
  std::string msg;
  EXPECT_EQ(code_of([&] { Device d(make_fd_transport(f.host_fd, "fake"), o); }, &msg), ErrorCode::kTimeout);
  EXPECT_NE(msg.find("hello: no reply within 100 ms from fake"), std::string::npos) << msg;
}

TEST(DeviceLink, ClosedLinkIsDeviceGone) {
  Fake f;
  close(f.dev_fd);
  f.dev_fd = -1;
  std::string msg;
  EXPECT_EQ(code_of([&] { Device d(make_fd_transport(f.host_fd, "fake"), DeviceOptions{}); }, &msg),
            ErrorCode::kDevice);
  EXPECT_NE(msg.find("device gone"), std::string::npos) << msg;
}

TEST(DeviceLink, BadCrcIsAProtocolError) {
  Fake f;
  auto t = f.serve([](const fw::FrameHeader& h) {
    auto r = frame(h.type | fw::kResponseBit, h.seq, std::vector<uint8_t>(40, 1));
    r[5] ^= 0x10;
    return r;
  });
  std::string msg;
  EXPECT_EQ(code_of([&] { Device d(make_fd_transport(f.host_fd, "fake"), DeviceOptions{}); }, &msg),
            ErrorCode::kProtocol);
  EXPECT_NE(msg.find("failed its check"), std::string::npos) << msg;
  t.join();
}

TEST(DeviceLink, VersionMismatchIsNamed) {
  Fake f;
  auto t = f.serve([](const fw::FrameHeader& h) {
    fw::HelloReply r;
    r.protocol_version = 7;
    r.min_version = 5;
    uint8_t buf[128];
    const size_t n = fw::encode(r, buf, sizeof buf);
    return frame(h.type | fw::kResponseBit, h.seq, std::vector<uint8_t>(buf, buf + n));
  });
  std::string msg;
  EXPECT_EQ(code_of([&] { Device d(make_fd_transport(f.host_fd, "fake"), DeviceOptions{}); }, &msg),
            ErrorCode::kProtocol);
  EXPECT_NE(msg.find("protocol version mismatch: fake speaks v5..v7, this SDK speaks v1..v1"),
            std::string::npos)
      << msg;
  t.join();
}

TEST(Transports, UnknownSchemeListsTheKnownOnes) {
  std::string msg;
  EXPECT_EQ(code_of([&] { open_transport("carrier-pigeon:1"); }, &msg), ErrorCode::kNotFound);
  EXPECT_NE(msg.find("known: qemu, serial, sim, unix"), std::string::npos) << msg;
  EXPECT_EQ(code_of([&] { open_transport("serial:/dev/does-not-exist"); }, &msg), ErrorCode::kNotFound);
  TransportOptions bad;
  bad.sim_speed = 0;
  EXPECT_EQ(code_of([&] { open_transport("sim", bad); }, &msg), ErrorCode::kInvalidArgument);
  EXPECT_NE(msg.find("sim_speed = 0"), std::string::npos) << msg;
}

}  // namespace
}  // namespace appfab::device
