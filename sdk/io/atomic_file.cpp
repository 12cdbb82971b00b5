#include "appfab/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "appfab/core/error.h"

namespace appfab {
namespace {

// The test disk budget: -1 = unlimited, else the bytes still free.
std::atomic<std::int64_t> g_budget{-1};

// How many of `n` bytes fit on the (test) disk; consumes them.
std::uint64_t take_budget(std::uint64_t n) {
  std::int64_t left = g_budget.load();
  for (;;) {
    if (left < 0) return n;
    const std::int64_t used = std::min<std::int64_t>(left, static_cast<std::int64_t>(n));
    if (g_budget.compare_exchange_weak(left, left - used)) return static_cast<std::uint64_t>(used);
  }
}

}  // namespace

void set_disk_budget_for_testing(std::optional<std::uint64_t> bytes) {
  g_budget = bytes ? static_cast<std::int64_t>(*bytes) : -1;
}

std::string temporary_path_for(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

void commit_temporary(const std::string& tmp, const std::string& path) {
  int fd = ::open(tmp.c_str(), O_RDWR);
  if (fd < 0) {
    const int err = errno;
    throw Error(ErrorCode::kIo, "cannot write '" + path + "': " + std::strerror(err));
  }
  struct stat st {};
  int err = 0;
  if (::fstat(fd, &st) == 0) {
    const auto size = static_cast<std::uint64_t>(st.st_size);
    const std::uint64_t fits = take_budget(size);
    if (fits < size) {
      // What a full disk leaves: the bytes that fitted, then ENOSPC.
      err = ::ftruncate(fd, static_cast<off_t>(fits)) == 0 ? ENOSPC : errno;
    }
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  ::close(fd);
  if (err != 0) {
    std::remove(tmp.c_str());
    throw Error(ErrorCode::kIo, "cannot write '" + path + "': " + std::strerror(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    std::remove(tmp.c_str());
    throw Error(ErrorCode::kIo, "cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(err));
  }
}

void write_file_atomic(const std::string& path, std::string_view content) {
  const std::string tmp = temporary_path_for(path);
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    throw Error(ErrorCode::kIo, "cannot write '" + path + "': " + std::strerror(errno));
  }
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  int err = errno;
  const bool closed = std::fclose(f) == 0;
  if (ok && !closed) err = errno;
  if (!ok || !closed) {
    std::remove(tmp.c_str());
    throw Error(ErrorCode::kIo, "cannot write '" + path + "': " + std::strerror(err));
  }
  commit_temporary(tmp, path);
}

void append_file_durable(const std::string& path, std::string_view text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    throw Error(ErrorCode::kIo, "cannot append to '" + path + "': " + std::strerror(err));
  }
  struct stat st {};
  int err = ::fstat(fd, &st) == 0 ? 0 : errno;
  if (err == 0) {
    const std::uint64_t fits = take_budget(text.size());
    const ssize_t n = ::write(fd, text.data(), fits);
    if (n < 0) {
      err = errno;
    } else if (static_cast<std::uint64_t>(n) < text.size()) {
      err = fits < text.size() ? ENOSPC : EIO;
    } else if (::fsync(fd) != 0) {
      err = errno;
    }
    // Cut a torn record off; should even that fail, readers ignore a torn last line (session.h).
    if (err != 0 && ::ftruncate(fd, st.st_size) != 0) err = ENOSPC;
  }
  ::close(fd);
  if (err != 0) throw Error(ErrorCode::kIo, "cannot append to '" + path + "': " + std::strerror(err));
}

namespace {

void refuse_non_regular(const std::string& path, const struct stat& st) {
  if (S_ISDIR(st.st_mode)) throw Error(ErrorCode::kIo, "cannot read '" + path + "': is a directory");
  if (!S_ISREG(st.st_mode))
    throw Error(ErrorCode::kIo, "cannot read '" + path + "': not a regular file (a device, pipe or socket)");
}

}  // namespace

void check_regular_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    throw Error(ErrorCode::kIo, "cannot read '" + path + "': " + std::strerror(err));
  }
  refuse_non_regular(path, st);
}

std::string read_file(const std::string& path, std::uint64_t max_bytes) {
  // O_NONBLOCK: opening a FIFO for reading must not wait for a writer; it is refused below.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    const int err = errno;
    throw Error(ErrorCode::kIo, "cannot read '" + path + "': " + std::strerror(err));
  }
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    throw Error(ErrorCode::kIo, "cannot read '" + path + "': " + std::strerror(err));
  }
  refuse_non_regular(path, st);
  const auto too_big = [&](const std::string& size) {
    return Error(ErrorCode::kFormat, "'" + path + "': " + size + " is larger than the " +
                                         format_bytes(max_bytes) + " this kind of file may hold");
  };
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes)
    throw too_big(format_bytes(static_cast<std::uint64_t>(st.st_size)));
  // Regular files do not block; clear O_NONBLOCK anyway so read() behaves as documented.
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  std::string out;
  out.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      throw Error(ErrorCode::kIo, "cannot read '" + path + "': " + std::strerror(err));
    }
    if (n == 0) break;
    // A file whose stat() size is 0 or stale (/proc, a file that grows) is capped here.
    if (out.size() + static_cast<std::size_t>(n) > max_bytes)
      throw too_big("more than " + format_bytes(max_bytes));
    out.append(buf, static_cast<std::size_t>(n));
  }
  return out;
}

}  // namespace appfab
