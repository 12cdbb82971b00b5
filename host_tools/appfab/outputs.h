// What the `appfab` commands read and write, checked once for every command, and how their results
// appear: complete or not at all.
//
// Contract
//   Inputs and outputs. A subcommand declares which of its options name files it reads
//   (reads / reads_folder) and which name files or folders it writes (writes / writes_folder, with
//   the suffixes of the files it writes beside an output, "<out>.json"). main() calls
//   check_outputs_spare_inputs(app) once, after parsing and before any command runs; it throws
//   Error(kInvalidArgument) naming both options and both paths when an output would replace an
//   input: the same file by identity (st_dev + st_ino: through "./x" spellings, symlinks and hard
//   links), an output folder that holds an input, or an output that is an input folder. Paths that
//   do not exist yet cannot be an input and pass.
//   Results. OutputFiles records the files and folders a command creates and removes them unless
//   commit() is called (a failed run leaves none of its outputs behind). StagedFolder builds a
//   result folder as "<out>.tmp.<pid>" beside it and renames it into place on commit(): a killed
//   run leaves at most that temporary, which the next run for the same folder removes when its pid
//   is dead; an existing <out> must be empty or a result of the same command (it holds `marker`).
//   require_complete_lens(lens.json): Error(kFormat) unless the lens folder holds the report.json
//   `lens design` writes last (a folder without it is incomplete).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace appfab::cli {

// The files an input option's value stands for (a lens folder: its lens.json and report.json).
using InputFiles = std::function<std::vector<std::string>(const std::string& value)>;

CLI::Option* reads(CLI::Option* option, InputFiles files = {});
CLI::Option* reads_folder(CLI::Option* option);
CLI::Option* writes(CLI::Option* option, std::vector<std::string> suffixes = {});
// An output with files beside it that are not "<out><suffix>" (measure: <base>.exr, <base>.csv, ...).
CLI::Option* writes(CLI::Option* option, InputFiles also_written);
CLI::Option* writes_folder(CLI::Option* option);

void check_outputs_spare_inputs(const CLI::App& app);

class OutputFiles {
 public:
  OutputFiles() = default;
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;
  ~OutputFiles();
  // Call before writing `path`: it is removed should the command fail.
  const std::string& file(const std::string& path);
  // Creates `path` (and its missing parents); those it created are removed should the command fail.
  // A folder that cannot be made is an Error(kIo) naming `what` (the option; default: the path).
  const std::string& folder(const std::string& path, std::string_view what = {});
  void commit() { committed_ = true; }

 private:
  std::vector<std::filesystem::path> files_, folders_;
  bool committed_ = false;
};

class StagedFolder {
 public:
  // `marker`: a file every result of this command holds (lens.json).
  StagedFolder(const std::string& out, const std::string& option, const std::string& marker);
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;
  ~StagedFolder();
  const std::string& path() const { return staged_; }  // write the result here
  void commit();                                       // renames it to `out`

 private:
  std::string out_, staged_;
  bool committed_ = false;
};

// Removes "<out>.tmp.<pid>" entries beside `out` whose process is gone.
void remove_stale_temporaries(const std::string& out);

void require_complete_lens(const std::string& lens_json_path);

}  // namespace appfab::cli
