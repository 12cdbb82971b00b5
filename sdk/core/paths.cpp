#include "appfab/core/paths.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "appfab/core/error.h"

namespace appfab {

std::string data_dir() {
  if (const char* env = std::getenv("APPFAB_DATA_DIR"); env && *env) return env;
  if (std::filesystem::is_directory(APPFAB_SOURCE_DATA_DIR)) return APPFAB_SOURCE_DATA_DIR;
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n > 0) {
    buf[n] = '\0';
    const auto beside = std::filesystem::path(buf).parent_path().parent_path() / "share" / "appfab" / "data";
    if (std::filesystem::is_directory(beside)) return beside.string();
  }
  // The library installed where it was configured to go (cmake --install; any program linking it).
  if (std::filesystem::is_directory(APPFAB_INSTALL_DATA_DIR)) return APPFAB_INSTALL_DATA_DIR;
  return APPFAB_SOURCE_DATA_DIR;
}

std::string data_path(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(data_dir()) / relative;
  if (!std::filesystem::exists(p))
    throw Error(ErrorCode::kNotFound, "data file '" + relative + "' not found in '" + data_dir() +
                                          "' (set APPFAB_DATA_DIR to the project's data/ folder)");
  return p.string();
}

}  // namespace appfab

namespace appfab {

void make_directories(const std::string& path, std::string_view what) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (!ec && std::filesystem::is_directory(path, ec)) return;
  if (!ec) ec = std::make_error_code(std::errc::not_a_directory);
  throw Error(ErrorCode::kIo,
              std::string(what) + " = '" + path + "': cannot create the folder: " + ec.message());
}

}  // namespace appfab
