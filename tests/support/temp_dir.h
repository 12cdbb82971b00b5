// Test support: a scratch folder <system temp>/<name>_<pid>, emptied when made and removed with the
// object, so tests of one binary that use different names never share files.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace appfab::testing {

struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string operator/(const std::string& s) const { return (path / s).string(); }
  std::string str() const { return path.string(); }
};

}  // namespace appfab::testing
