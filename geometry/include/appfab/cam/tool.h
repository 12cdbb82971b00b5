// Cutting tools for the 3-axis mill: V-bit, ball end and flat end, and their exact shapes.
//
// Contract
//   A Tool is rotationally symmetric about its axis. profile_mm(r) is the height of the lowest tool
//   surface above the tool tip at radial distance r_mm from the axis (0 <= r <= radius_mm()); it is
//   0 on the tip and grows monotonically outwards:
//     flat  (diameter D):             0
//     ball  (diameter D, R = D/2):    R - sqrt(R^2 - r^2)
//     V-bit (included angle a, tip flat diameter d, cutting diameter D):
//                                     0 for r <= d/2, (r - d/2) / tan(a/2) up to r = D/2
//   Outside radius_mm() the tool does not reach (the cutting part ends there; above it is the shank).
//   Spec strings (the CLI's --tool): "vbit:<included angle deg>:<tip flat diameter mm>[:<cutting
//   diameter mm>]", "ball:<diameter mm>", "flat:<diameter mm>". The V-bit's cutting diameter and the
//   feeds and spindle speed default from data/cam/tools.json.
//   scallop_height_mm(stepover) is the cusp left between two parallel passes on a flat surface:
//     ball: R - sqrt(R^2 - (s/2)^2); V-bit: 0 for s <= d, else (s - d)/2 / tan(a/2); flat: 0.
//   Errors: Error(kInvalidArgument) naming the spec string or field (angle outside (0, 180), a
//   non-positive diameter or one above kMaxToolDiameterMm, a tip flat not smaller than the cutting diameter,
//   a step-over not smaller than the tool's cutting width).
#pragma once

#include <string>

namespace appfab::cam {

enum class ToolKind { kFlat, kBall, kVBit };

// The widest cutting diameter a Tool may have, mm: the machines appfab writes for (desktop
// engravers and routers) hold shanks of a few mm; 100 mm is past any of them.
inline constexpr double kMaxToolDiameterMm = 100.0;

// A tool's profile with its constants worked out once (the drop-cutter evaluates it for every
// sample under the tool): the same values as Tool::profile_mm.
struct Profile {
  ToolKind kind = ToolKind::kFlat;
  double radius_mm = 0, flat_radius_mm = 0, tan_half_angle = 1;
  double operator()(double r_mm) const;
};

struct Tool {
  ToolKind kind = ToolKind::kFlat;
  double diameter_mm = 3.0;          // cutting diameter (V-bit: at the top of the cone)
  double included_angle_deg = 30.0;  // V-bit only
  double tip_flat_mm = 0.0;          // V-bit only: diameter of the flat at the tip
  double feed_mm_per_s = 10.0;       // cutting feed in XY
  double plunge_mm_per_s = 2.0;      // feed for moves that go down in Z
  double spindle_rpm = 18000;

  double radius_mm() const { return 0.5 * diameter_mm; }
  double profile_mm(double r_mm) const;  // see contract; r is clamped to [0, radius]
  Profile profile() const;
  // The height of the cutting part (where the tool reaches its full diameter).
  double cutting_length_mm() const { return profile_mm(radius_mm()); }
  double scallop_height_mm(double stepover_mm) const;
  std::string spec() const;  // canonical spec string, "vbit:30:0.1:3.175"
  std::string describe() const;
  void validate() const;
};

// Parses a spec string; unspecified fields come from data/cam/tools.json.
Tool parse_tool(const std::string& spec);

// The V-bit's default cutting diameter (mm) in data/cam/tools.json ("defaults.vbit"), the one
// parse_tool gives a "vbit:<deg>:<tip mm>" spec. Error(kFormat) "'<file>': <field.path>: <why>".
double default_vbit_diameter_mm();

}  // namespace appfab::cam
