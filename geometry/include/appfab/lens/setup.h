// LensSetup — the physical set-up of a steganographic lens (spec §4.2, §4.3.1, §4.5, §4.6).
//
// Contract
//   All lengths in millimetres. The lens is a square slab of side lens_mm lying in the frame
//     x ∈ [0, lens_mm] (right), y ∈ [0, lens_mm] (up, away from the viewer's chin), z up,
//   with its flat bottom on the plane z = 0 and its refracting top surface z = h(x, y) ≥ 0.
//   The source image lies on the plane z = −source_gap_mm (0: the lens lies on the print), centred
//   under the lens, source_width_mm wide (0: as wide as the lens; or from source_dpi when that is
//   > 0), row 0 of the image at the largest y. The pinhole eye sits at (lens_mm/2 + eye_dx_mm,
//   lens_mm/2 + eye_dy_mm, eye_mm): eye_mm is measured from the lens's bottom plane and must lie
//   above the lens (> max_thickness_mm); eye_dx_mm / eye_dy_mm (0: above the lens centre) move it
//   sideways, |offset| ≤ 10·lens_mm. Several eyes (multi-view lenses, §4.3.6) are several set-ups
//   that differ in the eye only (variants.h).
//   The lens is divided into facets × facets facets (N × N, §4.2), facet column i along x and facet
//   row j from the top (largest y) — the same order as the target image's tiles — and each facet
//   into microfacets × microfacets micro-facets (m × m, §4.3.5).
//   Facets search the source within a window search_fraction × source width wide (§4.6: 10 %).
//   Heights: the thinnest point of the finished lens is base_thickness_mm; a design that needs
//   more than max_thickness_mm (milling stock: 40 mm, §4.5) is rejected.
//   validate() throws Error(kInvalidArgument) naming the field and its value.
#pragma once

#include <string>

namespace appfab::lens {

// Refractive indices of lens materials (at ~589 nm).
// Acrylic (PMMA) 1.49: spec §4.5 mills acrylic blocks; n_D(PMMA) = 1.4905 (Sultanova et al. 2009,
// refractiveindex.info). Clear PolyJet resin (Stratasys VeroClear on the Objet Connex): 1.47 is a
// nominal value without a published datasheet source; measure your resin and pass --ior.
constexpr double kIorAcrylic = 1.49;
constexpr double kIorClearResin = 1.47;
// "acrylic" → 1.49, "resin" → 1.47; Error(kInvalidArgument) for another name.
double ior_preset(const std::string& name);

struct LensSetup {
  double lens_mm = 100.0;           // side of the square lens
  int facets = 32;                  // N: facets per side
  int microfacets = 11;             // m: micro-facets per facet side (§4.3.5, Fig. 4.4)
  double ior = kIorAcrylic;         // refractive index of the lens material
  double source_gap_mm = 0.0;       // lens bottom to the source plane
  double eye_mm = 400.0;            // eye height above the lens bottom plane
  double eye_dx_mm = 0.0;           // eye's offset from the lens centre along x (multi-view, §4.3.6)
  double eye_dy_mm = 0.0;           // ... and along y
  double base_thickness_mm = 20.0;  // thinnest point of the lens
  double max_thickness_mm = 40.0;   // thickest allowed point (mill stock, §4.5)
  double source_width_mm = 0.0;     // physical width of the source image; 0: from dpi or lens_mm
  double source_dpi = 0.0;          // used when source_width_mm == 0 and dpi > 0
  double search_fraction = 0.10;    // search window / source width (§4.6)

  void validate() const;
  double facet_mm() const { return lens_mm / facets; }
  double microfacet_mm() const { return lens_mm / (facets * microfacets); }
  // Physical width of a source image `width_px` pixels wide (source_width_mm, dpi, or lens_mm).
  double source_width_for(int width_px) const;
};

// Where a source image lies on the source plane: pixel (c, r) has its centre at
//   x = x0_mm + (c + 0.5)·pitch_mm,  y = y_top_mm − (r + 0.5)·pitch_mm.
struct SourcePlacement {
  double x0_mm = 0, y_top_mm = 0, pitch_mm = 1;
  int width_px = 0, height_px = 0;
  double width_mm() const { return width_px * pitch_mm; }
  double height_mm() const { return height_px * pitch_mm; }
  // Continuous pixel coordinates (centre of pixel c at c) of a point on the source plane.
  double col_of(double x_mm) const { return (x_mm - x0_mm) / pitch_mm - 0.5; }
  double row_of(double y_mm) const { return (y_top_mm - y_mm) / pitch_mm - 0.5; }
};
SourcePlacement place_source(const LensSetup& setup, int width_px, int height_px);

}  // namespace appfab::lens
