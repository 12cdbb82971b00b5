// Capture sessions that lose nothing: a folder that receives every frame and event as it arrives.
//
// Contract
//   Layout of a session folder DIR ("format": "appfab.session", docs/formats.md):
//     DIR/session.json      manifest: state ("capturing" | "complete"), kind, capture plan,
//                           device, camera, device geometry (embedded) and its hash, software
//     DIR/frames/<step>-<k>.png   the k-th frame of plan step <step>, 16-bit gray, raw DN
//     DIR/frames/<step>-<k>.json  its record: exposure, gain, timestamp, LED state, and the PNG's
//                           byte count and FNV-1a hash; written after the PNG, so the record is
//                           the commit point of the frame
//     DIR/events.jsonl      one JSON object per line (LED changes, firmware events), appended and
//                           fsync'ed line by line
//     DIR/lock              the pid of the process capturing into DIR
//   Every file except events.jsonl is written atomically (write to a temporary, fsync, rename).
//   open() ignores stray temporaries and a torn last event line (resume() removes both), and
//   treats a frame as present only when its record exists and the PNG matches the recorded size
//   and hash: a
//   half-written or corrupted file is never mistaken for a good one (read_frame re-checks).
//   A session whose state is "capturing" and whose lock holder is not running was interrupted
//   (kill -9, device unplugged, disk full): interrupted() is true; the capture can be resumed
//   (frames already present are kept) or the frames re-processed.
//   Errors: Error(kIo) for unwritable folders/files (disk full), Error(kFormat) naming the file for
//   a malformed manifest/record or a frame whose bytes do not match its record,
//   Error(kInvalidArgument) when creating over an existing session, Error(kDevice) when another
//   running process holds the lock.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "appfab/camera/camera.h"
#include "appfab/camera/device_geometry.h"

namespace appfab::capture {

struct CaptureStep {
  std::string name;  // [a-z0-9_] only, unique in a plan ("reflectance_b0", "profile_b0", "dark")
  camera::LedState led;
  std::vector<double> exposures_us;  // the HDR bracket, each > 0
};

// The capture plan ("format": "appfab.capture_plan"): what the instrument does in one run.
struct CapturePlan {
  std::string name = "standard";
  double gain = 1.0;
  std::vector<CaptureStep> steps;
  void validate(const std::string& where = "capture plan") const;
  // The same, naming fields under `field_prefix` ("plan." when embedded in a session).
  void validate(const std::string& where, const std::string& field_prefix) const;
  std::string hash() const;  // FNV-1a of the canonical JSON, 16 hex digits
  std::size_t frame_count() const;
};

// One reflectance and one profile step per band, plus a dark step with every exposure used.
CapturePlan standard_plan(int bands, const std::vector<double>& reflectance_exposures_us,
                          const std::vector<double>& profile_exposures_us, double drive = 1.0);

nlohmann::json to_json(const CapturePlan& plan);
CapturePlan plan_from_json(const nlohmann::json& j, const std::string& where);
CapturePlan read_plan(const std::string& path);

struct FrameRecord {
  std::string step;
  int index = 0;
  camera::LedState led;
  double exposure_us = 0, gain = 1;
  std::int64_t timestamp_ns = 0;
  std::uint64_t sequence = 0;
  int bit_depth = 12;
  std::uint64_t png_bytes = 0;
  std::string png_hash;
};

struct SessionInfo {
  std::string kind = "sample";  // "sample" | "calibration"
  CapturePlan plan;
  camera::DeviceGeometry geometry;
  nlohmann::json device = nlohmann::json::object();  // uri, serial, firmware version, board
  nlohmann::json camera = nlohmann::json::object();  // CameraInfo
  nlohmann::json extra = nlohmann::json::object();   // free: sample name, target, ...
};

class Session {
 public:
  // Creates DIR (and DIR/frames), writes the manifest in state "capturing" and takes the lock.
  static Session create(const std::string& dir, const SessionInfo& info);
  // Opens an existing session read-only (for processing or replay).
  static Session open(const std::string& dir);
  // Opens an interrupted session to continue capturing (takes the lock).
  static Session resume(const std::string& dir);
  ~Session();
  Session(Session&&) noexcept;
  Session& operator=(Session&&) = delete;
  Session(const Session&) = delete;

  const std::string& dir() const { return dir_; }
  const nlohmann::json& manifest() const { return manifest_; }
  bool complete() const;
  bool interrupted() const { return interrupted_; }
  const std::vector<std::string>& recovery_notes() const { return notes_; }
  CapturePlan plan() const;
  camera::DeviceGeometry geometry() const;
  std::string kind() const;

  bool has_frame(const std::string& step, int index) const;
  std::size_t frame_count() const { return records_.size(); }
  const FrameRecord& record(const std::string& step, int index) const;  // Error(kNotFound)
  void write_frame(const std::string& step, int index, const camera::Frame& frame,
                   const camera::LedState& led);
  camera::Frame read_frame(const std::string& step, int index) const;
  void append_event(nlohmann::json event);
  std::vector<nlohmann::json> events() const;
  void mark_complete();
  // Records why a capture stopped ({"reason", "where", "code"}) in the manifest's "interruptions"
  // and as an "interrupted" event, as far as the disk still takes it; never throws. The state
  // stays "capturing".
  void mark_interrupted(const nlohmann::json& why) noexcept;
  // "<where>: <reason>" of the last recorded interruption, "" when none was recorded.
  std::string last_interruption() const;

 private:
  Session() = default;
  void load();
  void take_lock();
  std::string frame_base(const std::string& step, int index) const;
  std::string dir_;
  nlohmann::json manifest_;
  std::vector<FrameRecord> records_;
  std::vector<std::string> notes_;
  bool interrupted_ = false;
  bool locked_ = false;
};

std::string fnv1a_hex(std::string_view bytes);

}  // namespace appfab::capture
