// The mill-aware design mode (spec §4.5–§4.6: "vertical transitions are limited in range due to the
// V-groove shape of the milling bit"): a lens surface a V-bit can cut everywhere.
//
// Contract
//   MillOptions describe the finishing V-bit (included angle, tip flat diameter, as cam/tool.h's
//   "vbit:<deg>:<tip mm>") and the design margins. The design tool is that V-bit widened: half-angle
//   + angle_margin_deg and tip flat + flat_margin_mm; slopes along x and y stay at most
//   90° − (half-angle + margin). A triangle of the surface can be steeper, by up to √2 in its gradient
//   where a ramp along x meets one along y (at facet corners): the default margin of 7° keeps even
//   those (cot 22° · √2 = 3.50, 74.1°) within the 30° V-bit's 75° flank.
//   mill_samples_per_facet(setup, options): the surface samples per facet side for a milled lens,
//   ceil(facet_mm / max_pitch_mm) clamped to [max(2, m), 64], so one sample is at most max_pitch_mm.
//   mill_surface(surface): the surface must be a regular grid (transition_fraction = 1/q: every
//   sample at (k + 0.5)·pitch, the CAM height map's own grid, surface.h). Returns its morphological
//   opening by the design tool (the best surface that tool can leave, evaluated on the samples):
//     tip(t) = max_w z(w) − h(w − t),  z'(c) = min_t tip(t) + h(c − t),
//     h(v) = min_{|u| ≤ ρ} s·‖v − u‖∞   (s = cot(design half-angle), ρ = design flat radius),
//   so every step between lenslets becomes a ramp no steeper than the design cone and every valley
//   at least the design flat wide; z' ≥ z, z' = z where the tool already reaches, max z' ≤ max z.
//   The L∞ pyramid is a union of round cones of the same axial slope, so a surface open for it is
//   open for the round V-bit (whose flank is steeper still): each cone dilation/erosion is an exact
//   two-pass 8-neighbour chamfer (Rosenfeld & Pfaltz 1966; exact for the chessboard distance).
//   MillSummary: the largest added material (mm), the fraction of the surface raised by more than
//   1 µm, and the steepest slope left (lenslets and transitions).
//   Errors: Error(kInvalidArgument) for bad options or a surface that is not a regular grid.
#pragma once

#include "appfab/lens/surface.h"

namespace appfab::lens {

struct MillOptions {
  double tool_angle_deg = 30.0;   // V-bit included angle (spec §4.5: the Roland's 30° V-bit)
  double tool_tip_flat_mm = 0.1;  // V-bit tip flat diameter
  double angle_margin_deg = 7.0;  // design half-angle = tool half-angle + this (see contract)
  double flat_margin_mm = 0.1;    // design tip flat = tool tip flat + this
  double max_pitch_mm = 0.05;     // surface sample pitch at most (the CAM map's default pixel)
  void validate() const;
  double design_half_angle_deg() const { return 0.5 * tool_angle_deg + angle_margin_deg; }
  double max_slope_deg() const { return 90.0 - design_half_angle_deg(); }
};

struct MillSummary {
  double max_fill_mm = 0;
  double raised_fraction = 0;
  double max_slope_deg = 0;
};

int mill_samples_per_facet(const LensSetup& setup, const MillOptions& options);
LensSurface mill_surface(const LensSurface& surface, const MillOptions& options, MillSummary* summary);

}  // namespace appfab::lens
