// Where appfab finds its shipped data files (ρ tables, CIE tables, machine profiles, examples).
//
// Contract
//   data_dir() is, in order: $APPFAB_DATA_DIR when set; the source tree's data/ folder recorded at
//   build time when it exists; <executable dir>/../share/appfab/data when it exists (an installed
//   appfab); <CMAKE_INSTALL_PREFIX>/share/appfab/data when it exists (a program linking the library
//   installed where it was configured to go); else the source path. data_path(rel) joins it with a
//   relative path and throws Error(kNotFound) naming both when the file does not exist.
//   make_directories(path, what) creates the folder `path` and its parents (nothing when it exists);
//   when it cannot (a parent is a file, /proc, no permission) it throws Error(kIo) naming `what` (the
//   option or field, e.g. "--out"), the path and the system's reason, where std::filesystem would
//   throw its own exception.
#pragma once

#include <string>
#include <string_view>

namespace appfab {
std::string data_dir();
std::string data_path(const std::string& relative);
void make_directories(const std::string& path, std::string_view what);
}  // namespace appfab
