#include "appfab/capture/session.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <sstream>

#include "appfab/camera/records.h"
#include "appfab/core/error.h"
#include "appfab/core/version.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/json_fields.h"
#include "appfab/io/json_file.h"
#include "appfab/io/png.h"

namespace appfab::capture {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void bad(const std::string& where, const std::string& field, const std::string& why) {
  json_field_error(where, field, why);
}

nlohmann::json parse_file(const std::string& path) { return read_json_file(path); }

std::string now_utc() { return camera::utc_now_iso8601(); }

bool pid_alive(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

long lock_pid(const std::string& dir) {
  const std::string path = dir + "/lock";
  if (!fs::exists(path)) return 0;
  try {
    return std::stol(read_file(path));
  } catch (const std::exception&) {
    return 0;  // a torn lock file: nobody holds it
  }
}

nlohmann::json led_json(const camera::LedState& l) {
  return {{"set", camera::led_set_name(l.set)}, {"channel", l.channel}, {"drive", l.drive}};
}

camera::LedState led_from(const JsonField& j) {
  camera::LedState l;
  const JsonField set = j["set"];
  const std::string name = set.text();
  try {
    l.set = camera::led_set_from_name(name);
  } catch (const Error& e) {
    set.fail(e.what());
  }
  l.channel = j["channel"].int32();
  l.drive = j["drive"].number();
  if (!(l.drive >= 0 && l.drive <= 1)) j["drive"].fail("must be in [0, 1]");
  return l;
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

}  // namespace

std::string fnv1a_hex(std::string_view bytes) { return camera::fnv1a_hex(bytes); }

// ---- capture plan ----------------------------------------------------------------------------

void CapturePlan::validate(const std::string& where) const { validate(where, ""); }

void CapturePlan::validate(const std::string& where, const std::string& prefix) const {
  if (steps.empty()) bad(where, prefix + "steps", "no steps");
  if (!(gain > 0 && std::isfinite(gain))) bad(where, prefix + "gain", "must be > 0");
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const auto& s = steps[i];
    const std::string pre = "steps[" + std::to_string(i) + "]";
    if (!valid_name(s.name))
      bad(where, prefix + pre + ".name", "'" + s.name + "' must be 1-64 characters of [a-z0-9_]");
    for (std::size_t k = 0; k < i; ++k) {
      if (steps[k].name == s.name) bad(where, prefix + pre + ".name", "'" + s.name + "' is used twice");
    }
    if (s.exposures_us.empty()) bad(where, prefix + pre + ".exposures_us", "empty bracket");
    for (double e : s.exposures_us) {
      if (!(e > 0 && std::isfinite(e)))
        bad(where, prefix + pre + ".exposures_us", "exposures must be finite and > 0");
    }
    if (!(s.led.drive >= 0 && s.led.drive <= 1)) bad(where, prefix + pre + ".led.drive", "must be in [0, 1]");
    if (s.led.channel < 0) bad(where, prefix + pre + ".led.channel", "must be >= 0");
  }
}

std::size_t CapturePlan::frame_count() const {
  std::size_t n = 0;
  for (const auto& s : steps) n += s.exposures_us.size();
  return n;
}

std::string CapturePlan::hash() const { return fnv1a_hex(to_json(*this).dump()); }

CapturePlan standard_plan(int bands, const std::vector<double>& refl_us, const std::vector<double>& prof_us,
                          double drive) {
  require(bands > 0, "standard_plan: bands", bands, "must be > 0");
  CapturePlan p;
  for (int b = 0; b < bands; ++b) {
    p.steps.push_back(
        {"reflectance_b" + std::to_string(b), {camera::LedState::Set::kReflectance, b, drive}, refl_us});
  }
  for (int b = 0; b < bands; ++b) {
    p.steps.push_back(
        {"profile_b" + std::to_string(b), {camera::LedState::Set::kProfile, b, drive}, prof_us});
  }
  std::vector<double> all = refl_us;
  for (double e : prof_us) {
    if (std::find(all.begin(), all.end(), e) == all.end()) all.push_back(e);
  }
  std::sort(all.begin(), all.end());
  p.steps.push_back({"dark", {}, all});
  p.validate("standard plan");
  return p;
}

nlohmann::json to_json(const CapturePlan& plan) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : plan.steps)
    steps.push_back({{"name", s.name}, {"led", led_json(s.led)}, {"exposures_us", s.exposures_us}});
  return {{"format", "appfab.capture_plan"},
          {"version", 1},
          {"name", plan.name},
          {"gain", plan.gain},
          {"steps", steps}};
}

namespace {

CapturePlan plan_from(const JsonField& doc) {
  check_header(doc, "appfab.capture_plan", 1);
  CapturePlan p;
  if (const auto name = doc.find("name"); name && name->json().is_string()) p.name = name->text();
  p.gain = doc.number_or("gain", p.gain);
  const JsonField steps = doc["steps"];
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const JsonField s = steps[i];
    CaptureStep st;
    st.name = s["name"].text();
    st.led = led_from(s["led"]);
    st.exposures_us = s["exposures_us"].numbers();
    p.steps.push_back(std::move(st));
  }
  p.validate(doc.file(), doc.path().empty() ? "" : doc.path() + ".");
  return p;
}

}  // namespace

CapturePlan plan_from_json(const nlohmann::json& j, const std::string& where) {
  return plan_from(JsonField(j, where));
}

CapturePlan read_plan(const std::string& path) { return plan_from_json(parse_file(path), path); }

// ---- session -----------------------------------------------------------------------------------

Session::~Session() {
  if (locked_ && !dir_.empty()) {
    std::error_code ec;
    fs::remove(dir_ + "/lock", ec);
  }
}

Session::Session(Session&& o) noexcept
    : dir_(std::move(o.dir_)),
      manifest_(std::move(o.manifest_)),
      records_(std::move(o.records_)),
      notes_(std::move(o.notes_)),
      interrupted_(o.interrupted_),
      locked_(o.locked_) {
  o.locked_ = false;
}

void Session::take_lock() {
  const long pid = lock_pid(dir_);
  if (pid != 0 && pid != ::getpid() && pid_alive(pid)) {
    throw Error(ErrorCode::kDevice,
                "session '" + dir_ + "' is being captured by process " + std::to_string(pid));
  }
  write_file_atomic(dir_ + "/lock", std::to_string(::getpid()) + "\n");
  locked_ = true;
}

Session Session::create(const std::string& dir, const SessionInfo& info) {
  info.plan.validate();
  info.geometry.validate();
  if (fs::exists(dir + "/session.json")) {
    throw Error(ErrorCode::kInvalidArgument,
                "'" + dir + "' already holds a session; use --resume to continue it, or another folder");
  }
  std::error_code ec;
  fs::create_directories(dir + "/frames", ec);
  if (ec) throw Error(ErrorCode::kIo, "cannot create session folder '" + dir + "': " + ec.message());
  Session s;
  s.dir_ = dir;
  s.take_lock();
  s.manifest_ = {{"format", "appfab.session"},
                 {"version", 1},
                 {"state", "capturing"},
                 {"kind", info.kind},
                 {"created_utc", now_utc()},
                 {"plan", to_json(info.plan)},
                 {"plan_hash", info.plan.hash()},
                 {"geometry", to_json(info.geometry)},
                 {"geometry_hash", info.geometry.hash()},
                 {"device", info.device},
                 {"camera", info.camera},
                 {"extra", info.extra},
                 {"software", std::string("appfab ") + version() + " (git " + git_revision() + ")"}};
  write_file_atomic(dir + "/session.json", s.manifest_.dump(2) + "\n");
  return s;
}

Session Session::open(const std::string& dir) {
  Session s;
  s.dir_ = dir;
  s.load();
  return s;
}

Session Session::resume(const std::string& dir) {
  Session s;
  s.dir_ = dir;
  s.load();
  s.take_lock();
  // Clean up what an interrupted writer left: temporaries and frames that failed their check.
  for (const auto& e : fs::directory_iterator(dir + "/frames")) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) {
      fs::remove(e.path());
      s.notes_.push_back("removed unfinished temporary " + name);
    }
  }
  if (s.complete()) throw Error(ErrorCode::kInvalidArgument, "session '" + dir + "' is already complete");
  // A torn last event line would sit in the middle once new events follow: cut it off.
  const std::string events = dir + "/events.jsonl";
  if (fs::exists(events)) {
    const std::string text = read_file(events);
    const std::size_t keep = text.empty() || text.back() == '\n' ? text.size() : text.rfind('\n') + 1;
    if (keep != text.size()) {
      std::error_code ec;
      fs::resize_file(events, keep, ec);  // rfind = npos (no newline): keep 0
      if (ec) throw Error(ErrorCode::kIo, "cannot repair '" + events + "': " + ec.message());
      s.notes_.push_back("removed a torn last event line (" + std::to_string(text.size() - keep) + " bytes)");
    }
  }
  return s;
}

void Session::load() {
  const std::string mpath = dir_ + "/session.json";
  if (!fs::exists(mpath))
    throw Error(ErrorCode::kNotFound, "'" + dir_ + "' is not a session folder (no session.json)");
  manifest_ = parse_file(mpath);
  check_header(manifest_, mpath, "appfab.session", 1);
  const JsonField doc(manifest_, mpath);
  doc["state"].text();
  plan_from(doc["plan"]);
  camera::device_geometry_from_json(doc["geometry"]);
  // Interrupted: still "capturing" but nobody running holds the lock (load() runs before resume()
  // takes the lock).
  const long pid = lock_pid(dir_);
  interrupted_ = manifest_["state"] == "capturing" && !(pid != 0 && pid_alive(pid));
  records_.clear();
  const std::string fdir = dir_ + "/frames";
  if (!fs::exists(fdir)) return;
  std::vector<fs::path> jsons;
  for (const auto& e : fs::directory_iterator(fdir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) {
      notes_.push_back("unfinished temporary " + name + " (ignored)");
      continue;
    }
    if (e.path().extension() == ".json") jsons.push_back(e.path());
  }
  std::sort(jsons.begin(), jsons.end());
  for (const auto& p : jsons) {
    const std::string where = p.string();
    nlohmann::json j;
    try {
      j = parse_file(where);
    } catch (const Error& e) {
      notes_.push_back(std::string("frame record unreadable, frame will be recaptured: ") + e.what());
      continue;
    }
    FrameRecord r;
    try {
      const JsonField rec(j, where);
      r.step = rec["step"].text();
      r.index = rec["index"].int32();
      r.led = led_from(rec["led"]);
      r.exposure_us = rec["exposure_us"].number();
      r.gain = rec["gain"].number();
      r.timestamp_ns = rec["timestamp_ns"].integer(std::numeric_limits<std::int64_t>::min(),
                                                   std::numeric_limits<std::int64_t>::max());
      r.sequence =
          static_cast<std::uint64_t>(rec["sequence"].integer(0, std::numeric_limits<std::int64_t>::max()));
      r.bit_depth = rec["bit_depth"].int32();
      r.png_bytes =
          static_cast<std::uint64_t>(rec["png_bytes"].integer(0, std::numeric_limits<std::int64_t>::max()));
      r.png_hash = rec["png_hash"].text();
    } catch (const Error& e) {
      if (e.code() != ErrorCode::kFormat) throw;
      notes_.push_back(std::string("frame record malformed (") + e.what() + "), frame will be recaptured");
      continue;
    }
    const std::string png = frame_base(r.step, r.index) + ".png";
    std::error_code ec;
    const auto size = fs::file_size(png, ec);
    if (ec || size != r.png_bytes) {
      notes_.push_back("frame " + r.step + "-" + std::to_string(r.index) +
                       ": PNG missing or of the wrong size, frame will be recaptured");
      continue;
    }
    if (fnv1a_hex(read_file(png)) != r.png_hash) {
      notes_.push_back("frame " + r.step + "-" + std::to_string(r.index) +
                       ": PNG does not match its hash, frame will be recaptured");
      continue;
    }
    records_.push_back(std::move(r));
  }
}

bool Session::complete() const { return manifest_.value("state", "") == "complete"; }
CapturePlan Session::plan() const {
  const std::string mpath = dir_ + "/session.json";
  return plan_from(JsonField(manifest_, mpath)["plan"]);
}
camera::DeviceGeometry Session::geometry() const {
  const std::string mpath = dir_ + "/session.json";
  return camera::device_geometry_from_json(JsonField(manifest_, mpath)["geometry"]);
}
std::string Session::kind() const { return manifest_.value("kind", "sample"); }

std::string Session::frame_base(const std::string& step, int index) const {
  return dir_ + "/frames/" + step + "-" + std::to_string(index);
}

bool Session::has_frame(const std::string& step, int index) const {
  for (const auto& r : records_) {
    if (r.step == step && r.index == index) return true;
  }
  return false;
}

const FrameRecord& Session::record(const std::string& step, int index) const {
  for (const auto& r : records_) {
    if (r.step == step && r.index == index) return r;
  }
  throw Error(ErrorCode::kNotFound,
              "session '" + dir_ + "': frame " + step + "-" + std::to_string(index) + " is missing");
}

void Session::write_frame(const std::string& step, int index, const camera::Frame& frame,
                          const camera::LedState& led) {
  require(locked_, "session '" + dir_ + "' was opened read-only");
  camera::validate_frame(frame, frame.pixels.width, frame.pixels.height,
                         "frame " + step + "-" + std::to_string(index));
  const std::string base = frame_base(step, index);
  write_png16(base + ".png", frame.pixels, 1);  // atomic (temporary + rename); zlib level 1: fast
  const std::string bytes = read_file(base + ".png");
  FrameRecord r{
      step,           index,           led,          frame.exposure_us, frame.gain, frame.timestamp_ns,
      frame.sequence, frame.bit_depth, bytes.size(), fnv1a_hex(bytes)};
  const nlohmann::json j = {{"format", "appfab.frame"},
                            {"version", 1},
                            {"step", step},
                            {"index", index},
                            {"led", led_json(led)},
                            {"exposure_us", r.exposure_us},
                            {"gain", r.gain},
                            {"timestamp_ns", r.timestamp_ns},
                            {"sequence", r.sequence},
                            {"bit_depth", r.bit_depth},
                            {"width_px", frame.pixels.width},
                            {"height_px", frame.pixels.height},
                            {"png_bytes", r.png_bytes},
                            {"png_hash", r.png_hash}};
  write_file_atomic(base + ".json", j.dump(2) + "\n");  // the commit point of the frame
  records_.push_back(std::move(r));
}

camera::Frame Session::read_frame(const std::string& step, int index) const {
  const FrameRecord& r = record(step, index);
  const std::string png = frame_base(step, index) + ".png";
  const std::string bytes = read_file(png);
  if (bytes.size() != r.png_bytes || fnv1a_hex(bytes) != r.png_hash) {
    throw Error(ErrorCode::kFormat, "'" + png + "': does not match its record (truncated or modified)");
  }
  const ImageF img = read_png(png);
  if (img.channels != 1) throw Error(ErrorCode::kFormat, "'" + png + "': not a gray frame");
  camera::Frame f;
  f.pixels = Image16(img.width, img.height, 1);
  for (std::size_t p = 0; p < img.data.size(); ++p) {
    const float v = img.data[p] * 65535.0f;
    f.pixels.data[p] = static_cast<std::uint16_t>(std::lround(v));
  }
  f.bit_depth = r.bit_depth;
  f.exposure_us = r.exposure_us;
  f.gain = r.gain;
  f.timestamp_ns = r.timestamp_ns;
  f.sequence = r.sequence;
  camera::validate_frame(f, img.width, img.height, "'" + png + "'");
  return f;
}

void Session::append_event(nlohmann::json event) {
  require(locked_, "session '" + dir_ + "' was opened read-only");
  if (!event.contains("host_time_ns")) event["host_time_ns"] = camera::monotonic_now_ns();
  append_file_durable(dir_ + "/events.jsonl", event.dump() + "\n");  // cut back on failure
}

void Session::mark_interrupted(const nlohmann::json& why) noexcept {
  if (!locked_) return;
  try {
    nlohmann::json record = why;
    record["utc"] = now_utc();
    if (!manifest_.contains("interruptions") || !manifest_["interruptions"].is_array())
      manifest_["interruptions"] = nlohmann::json::array();
    manifest_["interruptions"].push_back(record);
    write_file_atomic(dir_ + "/session.json", manifest_.dump(2) + "\n");
  } catch (const std::exception&) {
    // A full disk may refuse even this; the session is still recognised as interrupted by its
    // "capturing" state and the lock of a process that is gone.
  }
  try {
    nlohmann::json ev = why;
    ev["type"] = "interrupted";
    append_event(ev);
  } catch (const std::exception&) {
  }
}

std::string Session::last_interruption() const {
  if (!manifest_.contains("interruptions") || !manifest_["interruptions"].is_array() ||
      manifest_["interruptions"].empty())
    return "";
  const auto& r = manifest_["interruptions"].back();
  return r.value("where", "") + ": " + r.value("reason", "");
}

std::vector<nlohmann::json> Session::events() const {
  std::vector<nlohmann::json> out;
  const std::string path = dir_ + "/events.jsonl";
  if (!fs::exists(path)) return out;
  std::istringstream in(read_file(path));
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    try {
      out.push_back(parse_json(lines[i], path));
    } catch (const Error& e) {
      if (i + 1 == lines.size()) break;  // a torn last line from an interrupted append
      throw Error(e.code(), std::string(e.what()) + " (line " + std::to_string(i + 1) + ")");
    }
  }
  return out;
}

void Session::mark_complete() {
  require(locked_, "session '" + dir_ + "' was opened read-only");
  const CapturePlan p = plan();
  for (const auto& s : p.steps) {
    for (std::size_t k = 0; k < s.exposures_us.size(); ++k) {
      if (!has_frame(s.name, static_cast<int>(k))) {
        throw Error(ErrorCode::kInternal, "session '" + dir_ + "': cannot complete, frame " + s.name + "-" +
                                              std::to_string(k) + " is missing");
      }
    }
  }
  manifest_["state"] = "complete";
  manifest_["completed_utc"] = now_utc();
  write_file_atomic(dir_ + "/session.json", manifest_.dump(2) + "\n");
  interrupted_ = false;
}

}  // namespace appfab::capture
