// Transports: registry, fd-based links (unix socket, tty), and the spawned sim / QEMU instruments.
#include "appfab/device/transport.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "appfab/core/error.h"

extern char** environ;

namespace appfab::device {
namespace {

std::string sys_error() { return std::strerror(errno); }

class FdTransport : public Transport {
 public:
  FdTransport(int fd, std::string description, int child, std::string cleanup_dir)
      : fd_(fd), description_(std::move(description)), child_(child), cleanup_dir_(std::move(cleanup_dir)) {}
  ~FdTransport() override {
    if (fd_ >= 0) ::close(fd_);
    if (child_ > 0) {
      ::kill(child_, SIGTERM);
      for (int i = 0; i < 100; ++i) {
        if (::waitpid(child_, nullptr, WNOHANG) == child_) {
          child_ = -1;
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      if (child_ > 0) {
        ::kill(child_, SIGKILL);
        ::waitpid(child_, nullptr, 0);
      }
    }
    if (!cleanup_dir_.empty()) {
      std::error_code ec;
      std::filesystem::remove_all(cleanup_dir_, ec);
    }
  }
  void write(const std::uint8_t* data, std::size_t n) override {
    while (n > 0) {
      const ssize_t w = ::send(fd_, data, n, MSG_NOSIGNAL);
      if (w < 0 && errno == ENOTSOCK) {
        const ssize_t v = ::write(fd_, data, n);
        if (v > 0) {
          data += v;
          n -= static_cast<std::size_t>(v);
          continue;
        }
      }
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0)
        throw Error(ErrorCode::kDevice, "device gone: cannot write to " + description_ + ": " + sys_error());
      data += w;
      n -= static_cast<std::size_t>(w);
    }
  }
  std::size_t read(std::uint8_t* data, std::size_t cap, std::chrono::milliseconds timeout) override {
    pollfd p{fd_, POLLIN, 0};
    int r;
    do {
      r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    } while (r < 0 && errno == EINTR);
    if (r < 0) throw Error(ErrorCode::kDevice, "device gone: poll on " + description_ + ": " + sys_error());
    if (r == 0) return 0;
    const ssize_t n = ::read(fd_, data, cap);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) return 0;
    if (n <= 0) {
      std::string why = n < 0 ? ": " + sys_error() : std::string();
      int status = 0;
      for (int i = 0; child_ > 0 && i < 50; ++i) {
        if (::waitpid(child_, &status, WNOHANG) == child_) {
          why += WIFEXITED(status)
                     ? " (process exited with status " + std::to_string(WEXITSTATUS(status)) + ")"
                     : " (process killed by signal " + std::to_string(WTERMSIG(status)) + ")";
          child_ = -1;
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      throw Error(ErrorCode::kDevice, "device gone: " + description_ + " closed the link" + why);
    }
    return static_cast<std::size_t>(n);
  }
  std::string describe() const override { return description_; }

 private:
  int fd_;
  std::string description_;
  int child_;
  std::string cleanup_dir_;
};

std::map<std::string, TransportFactory>& registry() {
  static std::map<std::string, TransportFactory> r;
  return r;
}
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}

// Connects to a unix socket, retrying until `timeout`; stops early if `child` exits.
int connect_unix(const std::string& path, std::chrono::milliseconds timeout, int child,
                 const std::string& what) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof addr.sun_path)
    throw Error(ErrorCode::kInvalidArgument, "socket path too long: '" + path + "'");
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw Error(ErrorCode::kIo, "socket(): " + sys_error());
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) return fd;
    const std::string err = sys_error();
    ::close(fd);
    if (child > 0) {
      int status = 0;
      if (::waitpid(child, &status, WNOHANG) == child)
        throw Error(ErrorCode::kDevice, what + " exited (status " + std::to_string(WEXITSTATUS(status)) +
                                            ") before accepting connections on '" + path + "'");
    }
    if (std::chrono::steady_clock::now() > deadline)
      throw Error(child > 0 ? ErrorCode::kTimeout : ErrorCode::kNotFound,
                  "cannot connect to " + what + " at '" + path + "': " + err);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int spawn(const std::vector<std::string>& argv, const std::string& stderr_path = {}) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  if (!stderr_path.empty())
    posix_spawn_file_actions_addopen(&fa, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw Error(ErrorCode::kIo, "cannot start '" + argv[0] + "': " + std::strerror(rc));
  return pid;
}

std::string make_temp_dir(const char* prefix) {
  std::error_code ec;
  const auto base = std::filesystem::temp_directory_path(ec);  // $TMPDIR, else /tmp
  std::string tmpl = (ec ? std::string("/tmp") : base.string()) + "/" + prefix + "-XXXXXX";
  if (!::mkdtemp(tmpl.data())) throw Error(ErrorCode::kIo, "mkdtemp: " + sys_error());
  return tmpl;
}

std::string find_sim_binary(const TransportOptions& o) {
  if (!o.sim_binary.empty()) return o.sim_binary;
  if (const char* e = std::getenv("APPFAB_FW_SIM"); e && *e) return e;
  const std::string beside = executable_dir() + "/appfab_fw_sim";
  if (::access(beside.c_str(), X_OK) == 0) return beside;
  const std::string built = std::string(APPFAB_BUILD_BIN_DIR) + "/appfab_fw_sim";
  if (::access(built.c_str(), X_OK) == 0) return built;
  throw Error(ErrorCode::kNotFound, "the virtual instrument appfab_fw_sim was found neither at '" + beside +
                                        "' nor at '" + built + "' (set $APPFAB_FW_SIM)");
}

std::unique_ptr<Transport> open_sim(const std::string& rest, const TransportOptions& o) {
  if (!rest.empty()) {
    const int fd = connect_unix(rest, o.connect_timeout, -1, "sim");
    return make_fd_transport(fd, "sim at " + rest);
  }
  const std::string bin = find_sim_binary(o);
  const std::string dir = make_temp_dir("appfab-sim");
  const std::string sock = dir + "/sock";
  std::vector<std::string> argv{bin, "--socket", sock, "--once", "--speed", std::to_string(o.sim_speed)};
  if (!o.sim_trace.empty()) {
    argv.push_back("--trace");
    argv.push_back(o.sim_trace);
  }
  int pid = -1;
  try {
    pid = spawn(argv);
    const int fd = connect_unix(sock, o.connect_timeout, pid, "sim '" + bin + "'");
    // Connected: the socket's name is no longer needed (the sim serves one connection), so its
    // folder goes now, not at close: a process killed with -9 leaves nothing in /tmp behind.
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    return make_fd_transport(fd, "sim (pid " + std::to_string(pid) + ")", pid, "");
  } catch (...) {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    throw;
  }
}

std::unique_ptr<Transport> open_unix(const std::string& rest, const TransportOptions& o) {
  const int fd = connect_unix(rest, o.connect_timeout, -1, "unix socket");
  return make_fd_transport(fd, "unix:" + rest);
}

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default:
      throw Error(ErrorCode::kInvalidArgument, "baud = " + std::to_string(baud) + ": not a standard rate");
  }
}

std::unique_ptr<Transport> open_serial(const std::string& rest, const TransportOptions& o) {
  const int fd = ::open(rest.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw Error(ErrorCode::kNotFound, "cannot open serial port '" + rest + "': " + sys_error());
  termios t{};
  if (::tcgetattr(fd, &t) == 0) {
    ::cfmakeraw(&t);
    const speed_t b = baud_constant(o.baud);
    ::cfsetispeed(&t, b);
    ::cfsetospeed(&t, b);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    ::tcsetattr(fd, TCSANOW, &t);
  }
  return make_fd_transport(fd, "serial:" + rest);
}

std::string default_qemu_image() {
  if (const char* e = std::getenv("APPFAB_FW_IMAGE"); e && *e) return e;
  return APPFAB_FW_MPS2_IMAGE;
}

std::unique_ptr<Transport> open_qemu(const std::string& rest, const TransportOptions& o) {
  const std::string image = !o.image.empty() ? o.image : !rest.empty() ? rest : default_qemu_image();
  if (::access(image.c_str(), R_OK) != 0)
    throw Error(ErrorCode::kNotFound,
                "firmware image '" + image +
                    "' not found (build the mps2-an386 image: arm-none-eabi-gcc must be "
                    "installed when configuring, or pass --image PATH)");
  const std::string dir = make_temp_dir("appfab-qemu");
  const std::string sock = dir + "/uart";
  // The host listens and QEMU connects as the client: no early UART output is lost
  // (shared/notes/qemu-cortex-m.md, pitfall 4).
  const int lfd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, sock.c_str(), sock.size() + 1);
  if (lfd < 0 || ::bind(lfd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(lfd, 1) != 0)
    throw Error(ErrorCode::kIo, "cannot listen on '" + sock + "': " + sys_error());
  std::vector<std::string> argv{"/usr/bin/qemu-system-arm",
                                "-M",
                                "mps2-an386",
                                "-nographic",
                                "-monitor",
                                "none",
                                "-semihosting-config",
                                "enable=on,target=native",
                                "-kernel",
                                image,
                                "-chardev",
                                "socket,id=ser0,path=" + sock,
                                "-serial",
                                "chardev:ser0"};
  if (o.qemu_icount) {
    argv.push_back("-icount");
    argv.push_back("shift=" + std::to_string(o.qemu_icount_shift) + ",sleep=off");
  }
  int pid = -1;
  try {
    pid = spawn(argv, dir + "/qemu.log");
    pollfd p{lfd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(o.connect_timeout.count())) <= 0)
      throw Error(ErrorCode::kTimeout, "QEMU did not connect to its UART socket '" + sock + "'");
    const int fd = ::accept4(lfd, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) throw Error(ErrorCode::kIo, "accept: " + sys_error());
    ::close(lfd);
    return make_fd_transport(fd, "qemu mps2-an386 (pid " + std::to_string(pid) + ", " + image + ")", pid,
                             dir);
  } catch (...) {
    ::close(lfd);
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    throw;
  }
}

void register_builtins() {
  static std::once_flag once;
  std::call_once(once, [] {
    registry().emplace("sim", open_sim);
    registry().emplace("unix", open_unix);
    registry().emplace("serial", open_serial);
    registry().emplace("qemu", open_qemu);
  });
}

}  // namespace

void TransportOptions::validate() const {
  require(sim_speed > 0 && sim_speed <= 1e6, "sim_speed", sim_speed, "must be in (0, 1e6]");
  require(connect_timeout.count() > 0, "connect_timeout_ms", static_cast<double>(connect_timeout.count()),
          "must be > 0");
  require(baud > 0, "baud", baud, "must be > 0");
  require(qemu_icount_shift >= 0 && qemu_icount_shift <= 10, "qemu_icount_shift", qemu_icount_shift,
          "must be 0..10");
}

void register_transport(const std::string& scheme, TransportFactory factory) {
  register_builtins();
  std::lock_guard<std::mutex> lock(registry_mutex());
  registry()[scheme] = std::move(factory);
}

std::vector<std::string> transport_schemes() {
  register_builtins();
  std::lock_guard<std::mutex> lock(registry_mutex());
  std::vector<std::string> out;
  for (const auto& [k, v] : registry()) out.push_back(k);
  return out;
}

std::unique_ptr<Transport> open_transport(const std::string& uri, const TransportOptions& options) {
  options.validate();
  register_builtins();
  const auto colon = uri.find(':');
  const std::string scheme = uri.substr(0, colon);
  const std::string rest = colon == std::string::npos ? std::string() : uri.substr(colon + 1);
  TransportFactory f;
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    auto it = registry().find(scheme);
    if (it != registry().end()) f = it->second;
  }
  if (!f) {
    std::string known;
    for (const auto& s : transport_schemes()) known += (known.empty() ? "" : ", ") + s;
    throw Error(ErrorCode::kNotFound,
                "device URI '" + uri + "': unknown scheme '" + scheme + "' (known: " + known + ")");
  }
  return f(rest, options);
}

std::unique_ptr<Transport> make_fd_transport(int fd, std::string description, int child_pid,
                                             std::string cleanup_dir) {
  return std::make_unique<FdTransport>(fd, std::move(description), child_pid, std::move(cleanup_dir));
}

std::string executable_dir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

}  // namespace appfab::device
