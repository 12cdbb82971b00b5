// What the commands read and write (outputs.h): the one check that no output replaces an input, and
// results that are complete or absent.
#include "outputs.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <map>
#include <optional>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"

namespace appfab::cli {
namespace fs = std::filesystem;
namespace {

enum class Role { kReads, kReadsFolder, kWrites, kWritesFolder };

struct Declared {
  Role role;
  InputFiles files;                   // kReads
  std::vector<std::string> suffixes;  // kWrites
  InputFiles also;                    // kWrites
};

std::map<const CLI::Option*, Declared>& declared() {
  static std::map<const CLI::Option*, Declared> d;
  return d;
}

struct FileId {
  dev_t dev;
  ino_t ino;
  bool operator==(const FileId& o) const { return dev == o.dev && ino == o.ino; }
};

// The identity of what `path` names (following symlinks); none when it does not exist.
std::optional<FileId> file_id(const std::string& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
}

// A path the command reads or writes, and the option (and value) that names it.
struct Named {
  std::string option, value, path;
  bool folder = false;
};

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

// Every regular file under `dir` (bounded: a folder of inputs, not a file system).
std::vector<std::string> files_under(const std::string& dir) {
  constexpr int kMaxFiles = 100000;
  std::vector<std::string> out;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end && static_cast<int>(out.size()) < kMaxFiles; it.increment(ec)) {
    std::error_code e2;
    if (it->is_regular_file(e2)) out.push_back(it->path().string());
  }
  return out;
}

void collect(const CLI::App& app, std::vector<Named>& inputs, std::vector<Named>& outputs) {
  for (const CLI::Option* opt : app.get_options()) {
    const auto d = declared().find(opt);
    if (d == declared().end()) continue;
    std::vector<std::string> values = opt->results();
    if (values.empty() && !opt->get_default_str().empty()) values.push_back(opt->get_default_str());
    const std::string name = opt->get_name();
    for (const auto& v : values) {
      if (v.empty()) continue;
      switch (d->second.role) {
        case Role::kReads:
          for (const auto& f : d->second.files ? d->second.files(v) : std::vector<std::string>{v})
            inputs.push_back({name, v, f, false});
          break;
        case Role::kReadsFolder:
          inputs.push_back({name, v, v, true});
          for (const auto& f : files_under(v)) inputs.push_back({name, v, f, false});
          break;
        case Role::kWrites:
          outputs.push_back({name, v, v, false});
          for (const auto& s : d->second.suffixes) outputs.push_back({name, v, v + s, false});
          if (d->second.also)
            for (const auto& f : d->second.also(v)) outputs.push_back({name, v, f, false});
          break;
        case Role::kWritesFolder: outputs.push_back({name, v, v, true}); break;
      }
    }
  }
  for (const CLI::App* sub : app.get_subcommands()) collect(*sub, inputs, outputs);
}

// Whether `path` or one of its ancestors is the folder `folder`.
bool inside(const std::string& path, const FileId& folder) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) return false;
  for (p = p.parent_path();; p = p.parent_path()) {
    if (const auto id = file_id(p.string()); id && *id == folder) return true;
    if (p == p.root_path() || p.empty()) return false;
  }
}

std::string names(const Named& n) {
  return n.option + " " + in_quotes(n.value) + (n.path != n.value ? " (" + in_quotes(n.path) + ")" : "");
}

bool pid_alive(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

}  // namespace

CLI::Option* reads(CLI::Option* option, InputFiles files) {
  declared()[option] = {Role::kReads, std::move(files), {}, {}};
  return option;
}
CLI::Option* reads_folder(CLI::Option* option) {
  declared()[option] = {Role::kReadsFolder, {}, {}, {}};
  return option;
}
CLI::Option* writes(CLI::Option* option, std::vector<std::string> suffixes) {
  declared()[option] = {Role::kWrites, {}, std::move(suffixes), {}};
  return option;
}
CLI::Option* writes(CLI::Option* option, InputFiles also_written) {
  declared()[option] = {Role::kWrites, {}, {}, std::move(also_written)};
  return option;
}
CLI::Option* writes_folder(CLI::Option* option) {
  declared()[option] = {Role::kWritesFolder, {}, {}, {}};
  return option;
}

void check_outputs_spare_inputs(const CLI::App& app) {
  std::vector<Named> inputs, outputs;
  collect(app, inputs, outputs);
  for (const auto& o : outputs) {
    const auto oid = file_id(o.path);
    if (!oid) continue;  // not there yet: it cannot be an input, nor hold one
    for (const auto& i : inputs) {
      const auto iid = file_id(i.path);
      if (!iid) continue;
      const std::string why = " (choose another " + o.option + ")";
      if (*oid == *iid)
        throw Error(ErrorCode::kInvalidArgument, names(o) + " is the same " + (i.folder ? "folder" : "file") +
                                                     " as the input " + names(i) +
                                                     ": an output may not replace an input" + why);
      if (o.folder && inside(i.path, *oid))
        throw Error(ErrorCode::kInvalidArgument,
                    names(o) + " is a folder that holds the input " + names(i) +
                        ": an output may not replace an input (the result folder replaces what it holds)" +
                        why);
    }
  }
  for (const auto& o : outputs) remove_stale_temporaries(o.path);
}

void remove_stale_temporaries(const std::string& out) {
  if (out.empty()) return;
  const fs::path p = fs::path(out).lexically_normal();
  if (p.filename().empty()) return;
  // "<out>.tmp.<pid>": a staged file or folder; "<out>.old.<pid>": an earlier result moved aside.
  const std::string tmp = p.filename().string() + ".tmp.", old = p.filename().string() + ".old.";
  const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const bool is_tmp = name.size() > tmp.size() && name.compare(0, tmp.size(), tmp) == 0;
    const bool is_old = name.size() > old.size() && name.compare(0, old.size(), old) == 0;
    if (!is_tmp && !is_old) continue;
    const std::string digits = name.substr(tmp.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::stol(digits);
    if (pid_alive(pid)) continue;
    std::error_code e2;
    fs::remove_all(it->path(), e2);
  }
}

OutputFiles::~OutputFiles() {
  if (committed_) return;
  std::error_code ec;
  for (auto it = files_.rbegin(); it != files_.rend(); ++it) fs::remove(*it, ec);
  for (auto it = folders_.rbegin(); it != folders_.rend(); ++it) fs::remove_all(*it, ec);
}

const std::string& OutputFiles::file(const std::string& path) {
  files_.emplace_back(path);
  return path;
}

const std::string& OutputFiles::folder(const std::string& path, std::string_view what) {
  if (path.empty()) return path;
  // The missing ancestors, outermost first: the outermost one created is what a failure removes.
  fs::path p = fs::absolute(fs::path(path).lexically_normal());
  fs::path first_missing;
  for (fs::path q = p; !q.empty() && q != q.root_path(); q = q.parent_path()) {
    std::error_code ec;
    if (fs::exists(q, ec)) break;
    first_missing = q;
  }
  make_directories(p.string(), what.empty() ? std::string_view(path) : what);
  if (!first_missing.empty()) folders_.push_back(first_missing);
  return path;
}

StagedFolder::StagedFolder(const std::string& out, const std::string& option, const std::string& marker)
    : out_(fs::path(out).lexically_normal().string()) {
  if (!out_.empty() && out_.back() == '/' && out_.size() > 1) out_.pop_back();
  std::error_code ec;
  const auto st = fs::status(out_, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st))
      throw Error(ErrorCode::kInvalidArgument,
                  option + " " + in_quotes(out) + ": exists and is not a folder");
    if (!fs::is_empty(out_, ec) && !fs::exists(fs::path(out_) / marker, ec))
      throw Error(
          ErrorCode::kInvalidArgument,
          option + " " + in_quotes(out) + ": the folder holds other files and no " + marker +
              " (it is not an earlier result, which would be replaced as a whole); choose a new or empty "
              "folder");
  }
  remove_stale_temporaries(out_);
  staged_ = out_ + ".tmp." + std::to_string(::getpid());
  fs::remove_all(staged_, ec);
  make_directories(staged_, option);
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staged_, ec);
}

void StagedFolder::commit() {
  std::error_code ec;
  const std::string old = out_ + ".old." + std::to_string(::getpid());
  const bool had = fs::exists(out_, ec);
  if (had) {
    fs::rename(out_, old, ec);
    if (ec)
      throw Error(ErrorCode::kIo, "cannot move the earlier " + in_quotes(out_) + " aside: " + ec.message());
  }
  fs::rename(staged_, out_, ec);
  if (ec) {
    std::error_code back;
    if (had) fs::rename(old, out_, back);
    throw Error(ErrorCode::kIo,
                "cannot rename " + in_quotes(staged_) + " to " + in_quotes(out_) + ": " + ec.message());
  }
  committed_ = true;
  if (had) fs::remove_all(old, ec);
}

void require_complete_lens(const std::string& lens_json_path) {
  const fs::path report = fs::path(lens_json_path).parent_path() / "report.json";
  std::error_code ec;
  if (!fs::is_regular_file(report, ec))
    throw Error(ErrorCode::kFormat, in_quotes(lens_json_path) +
                                        ": its folder has no report.json, which `appfab lens "
                                        "design` writes last: an incomplete (interrupted) "
                                        "result; design the lens again");
}

}  // namespace appfab::cli
