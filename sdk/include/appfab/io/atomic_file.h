// Atomic file writes: the content goes to "<path>.tmp.<pid>", is flushed and fsync'ed, then renamed
// over `path`. A reader therefore sees either the old file or the complete new one, never a
// half-written one. Errors: Error(kIo) naming the path and the system error.
//   append_file_durable(path, text) appends `text` in one write and fsyncs it; when the write or the
//   fsync fails (disk full) the file is cut back to its old length, so no torn record stays behind,
//   and Error(kIo) names the path and the system error.
//   read_file(path, max_bytes) returns the whole content of a regular file of at most max_bytes
//   bytes (input_limits.h: kMaxFileBytes unless a reader passes its kind's cap). It refuses what is
//   not a regular file before reading a byte (a directory, /dev/zero, a FIFO, a socket): Error(kIo)
//   "cannot read 'P': is a directory"; a larger file: Error(kFormat) naming the path, its size and
//   the cap. The cap is also enforced while reading, for files whose size stat() does not know
//   (/proc). Unreadable files: Error(kIo) naming the path and the system error.
//   check_regular_file(path) throws the same Error(kIo) for a missing file, a directory or a
//   non-regular file, for readers that open files themselves (PNG, EXR).
//   set_disk_budget_for_testing(n): for tests of a full disk. While set, commit_temporary and
//   append_file_durable count the bytes of what they write against n; the write that crosses it
//   fails as a full disk makes it fail (errno ENOSPC; the temporary is left with the bytes that
//   fitted, then removed like any failed write). std::nullopt (the default) removes the limit.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "appfab/io/input_limits.h"

namespace appfab {

void write_file_atomic(const std::string& path, std::string_view content);
std::string read_file(const std::string& path, std::uint64_t max_bytes = kMaxFileBytes);
void check_regular_file(const std::string& path);

// The temporary name write_file_atomic and the image writers use for `path`.
std::string temporary_path_for(const std::string& path);
// fsync + rename(tmp, path); removes tmp and throws Error(kIo) on failure.
void commit_temporary(const std::string& tmp, const std::string& path);

void append_file_durable(const std::string& path, std::string_view text);

void set_disk_budget_for_testing(std::optional<std::uint64_t> bytes);

}  // namespace appfab
