// appfab_fw_sim — the virtual instrument: firmware/core compiled for Linux as a process.
//
//   appfab_fw_sim --socket PATH [--speed F] [--ticks-per-us N] [--trace PATH] [--once]
//                 [--unplug-at-step K]
//
// It listens on a unix stream socket and speaks the instrument protocol (docs/protocol.md) with one
// client at a time. Its clock is simulated: device ticks advance at `speed` × ticks_per_us per real
// microsecond (speed 1 = real time; speed 1000 runs a 10-minute program in 0.6 s). The timer
// "interrupt" fires exactly at each deadline tick the core asks for (a discrete-event clock), so
// edge ticks never depend on host scheduling; handling an event takes no simulated time. A client
// disconnecting is a host loss (every LED off; a running program stops with heartbeat_lost). --trace writes
// every LED and trigger change as one JSON line {"tick":T,"set":S,"channel":C,"level":L} or
// {"tick":T,"trigger":0|1}: the LED state over time, for a simulated camera. --once exits after the first
// client leaves. A watchdog (alarm(2), 5 s) kills the process if its loop ever stops turning.
// --unplug-at-step K (for tests of a lost device): when the LED of program step K (0-based: the
// K+1-th LED switched on) lights, the instrument loses power — the link closes mid-run and the
// process exits with status 3, as an unplugged USB instrument vanishes.
#include <poll.h>
#include <signal.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "appfab_fw/instrument.h"

namespace {

using namespace appfab::fw;

int64_t mono_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Device ticks as a function of CLOCK_MONOTONIC: tick = (t - base) * ticks_per_ns.
struct SimClock {
  double ticks_per_ns = 1e-3;
  int64_t base_ns = mono_ns();
  uint64_t now() const {
    const int64_t dt = mono_ns() - base_ns;
    return dt <= 0 ? 0 : static_cast<uint64_t>(static_cast<double>(dt) * ticks_per_ns);
  }
  // Real time (CLOCK_MONOTONIC ns) at which the clock reaches `tick`.
  int64_t real_ns(uint64_t tick) const {
    return base_ns + static_cast<int64_t>(static_cast<double>(tick) / ticks_per_ns) + 1;
  }
};

class SimHal : public Hal {
 public:
  SimClock clock;
  int fd = -1;
  FILE* trace = nullptr;
  // Discrete-event time: while the core handles one event (a timer deadline, a chunk of host bytes)
  // the clock is latched at that event's tick, so handling takes no simulated time.
  bool latched = false;
  uint64_t latch = 0;

  uint64_t now_ticks() override { return latched ? latch : clock.now(); }
  void begin(uint64_t tick) {
    latched = true;
    latch = tick;
  }
  void end() { latched = false; }
  long unplug_at_led_on = -1;  // --unplug-at-step: the LED-on count at which power goes
  bool unplugged = false;
  void set_led(uint8_t set, uint8_t channel, uint16_t level) override {
    const unsigned i = set * kChannelsPerSet + channel;
    if (i < kLedSets * kChannelsPerSet && levels_[i] == 0 && level > 0 && leds_on_++ == unplug_at_led_on)
      unplugged = true;
    if (i < kLedSets * kChannelsPerSet && levels_[i] != level) {
      levels_[i] = level;
      if (trace)
        std::fprintf(trace, "{\"tick\":%llu,\"set\":%u,\"channel\":%u,\"level\":%u}\n",
                     static_cast<unsigned long long>(stamp()), set, channel, level);
    }
  }
  void set_trigger(bool high) override {
    if (high != trigger_) {
      trigger_ = high;
      if (trace)
        std::fprintf(trace, "{\"tick\":%llu,\"trigger\":%d}\n", static_cast<unsigned long long>(stamp()),
                     high ? 1 : 0);
    }
  }
  void write(const uint8_t* data, size_t n) override {
    while (fd >= 0 && n > 0) {
      const ssize_t w = ::send(fd, data, n, MSG_NOSIGNAL);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) return;  // the host is gone; the read side notices
      data += w;
      n -= static_cast<size_t>(w);
    }
  }
  void kick_watchdog() override { alarm(5); }

 private:
  uint64_t stamp() { return now_ticks(); }
  uint16_t levels_[kLedSets * kChannelsPerSet] = {};
  bool trigger_ = false;
  long leds_on_ = 0;
};

void usage() {
  std::fprintf(stderr,
               "usage: appfab_fw_sim --socket PATH [--speed F] [--ticks-per-us N] [--trace PATH] [--once]"
               " [--unplug-at-step K]\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string socket_path, trace_path;
  double speed = 1.0;
  unsigned long tpu = 1;
  bool once = false;
  long unplug_at_step = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "appfab_fw_sim: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--socket") {
      socket_path = value();
    } else if (a == "--speed") {
      speed = std::strtod(value(), nullptr);
    } else if (a == "--ticks-per-us") {
      tpu = std::strtoul(value(), nullptr, 10);
    } else if (a == "--trace") {
      trace_path = value();
    } else if (a == "--unplug-at-step") {
      unplug_at_step = std::strtol(value(), nullptr, 10);
      if (unplug_at_step < 0) {
        usage();
        return 2;
      }
    } else if (a == "--once") {
      once = true;
    } else {
      usage();
      return 2;
    }
  }
  if (socket_path.empty() || !(speed > 0 && speed <= 1e6) || tpu == 0 || tpu > 1000) {
    usage();
    std::fprintf(stderr, "appfab_fw_sim: need --socket, 0 < speed <= 1e6, 1 <= ticks-per-us <= 1000\n");
    return 2;
  }
  signal(SIGPIPE, SIG_IGN);

  SimHal hal;
  hal.unplug_at_led_on = unplug_at_step;
  hal.clock.ticks_per_ns = speed * static_cast<double>(tpu) / 1000.0;
  if (!trace_path.empty()) {
    hal.trace = std::fopen(trace_path.c_str(), "w");
    if (!hal.trace) {
      std::fprintf(stderr, "appfab_fw_sim: cannot write trace '%s': %s\n", trace_path.c_str(),
                   std::strerror(errno));
      return 1;
    }
    setvbuf(hal.trace, nullptr, _IOLBF, 0);
  }
  uint32_t nonce = 0;
  if (getrandom(&nonce, sizeof nonce, 0) != sizeof nonce) nonce = static_cast<uint32_t>(mono_ns() ^ getpid());
  BoardInfo info;
  info.name = "sim";
  info.fw_major = 0;
  info.fw_minor = 1;
  info.fw_patch = 0;
  info.capabilities = kCapHardwareTrigger | kCapFrameWindow | kCapSimulatedClock | kCapWatchdog;
  info.boot_nonce = nonce;
  info.reset_cause = static_cast<uint8_t>(ResetCause::kPowerOn);
  Limits limits;
  limits.ticks_per_us = static_cast<uint32_t>(tpu);
  static Instrument inst(hal, info, limits);  // ~40 kB: static, not on the stack

  const int lfd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (socket_path.size() >= sizeof addr.sun_path) {
    std::fprintf(stderr, "appfab_fw_sim: socket path too long: '%s'\n", socket_path.c_str());
    return 2;
  }
  std::memcpy(addr.sun_path, socket_path.c_str(), socket_path.size() + 1);
  unlink(socket_path.c_str());
  if (lfd < 0 || bind(lfd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || listen(lfd, 1) != 0) {
    std::fprintf(stderr, "appfab_fw_sim: cannot listen on '%s': %s\n", socket_path.c_str(),
                 std::strerror(errno));
    return 1;
  }

  for (;;) {
    hal.kick_watchdog();
    pollfd lp{lfd, POLLIN, 0};
    if (poll(&lp, 1, 500) <= 0) continue;
    const int cfd = accept4(lfd, nullptr, nullptr, SOCK_CLOEXEC);
    if (cfd < 0) continue;
    hal.fd = cfd;
    for (;;) {
      const uint64_t deadline = inst.next_deadline();
      int64_t wait_ns = 200'000'000;  // the loop turns at least every 200 ms (watchdog)
      if (deadline != Instrument::kNever) {
        const int64_t until = hal.clock.real_ns(deadline) - mono_ns();
        if (until < wait_ns) wait_ns = until < 0 ? 0 : until;
      }
      timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000), static_cast<long>(wait_ns % 1'000'000'000)};
      pollfd p{cfd, POLLIN, 0};
      const int pr = ppoll(&p, 1, &ts, nullptr);
      // Timer first: every deadline that has passed fires at its own tick, in order.
      const uint64_t now = hal.clock.now();
      for (uint64_t d = inst.next_deadline(); d != Instrument::kNever && d <= now; d = inst.next_deadline()) {
        hal.begin(d);
        inst.on_timer(d);
        hal.end();
        if (hal.unplugged) {
          // Power gone at this tick: what was queued before it goes out, then the link drops.
          inst.poll();
          close(cfd);
          close(lfd);
          unlink(socket_path.c_str());
          if (hal.trace) std::fclose(hal.trace);
          std::_Exit(3);
        }
      }
      if (pr > 0 && (p.revents & (POLLIN | POLLHUP | POLLERR))) {
        uint8_t buf[4096];
        const ssize_t n = read(cfd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        hal.begin(now);
        if (n <= 0) {
          inst.host_lost(hal.latch);
          hal.end();
          inst.poll();
          break;
        }
        inst.receive(buf, static_cast<size_t>(n));
        hal.end();
      }
      inst.poll();
    }
    hal.fd = -1;
    close(cfd);
    if (once) break;
  }
  close(lfd);
  unlink(socket_path.c_str());
  if (hal.trace) std::fclose(hal.trace);
  return 0;
}
