#include "appfab/lens/setup.h"

#include <cmath>

#include "appfab/core/error.h"

namespace appfab::lens {

double ior_preset(const std::string& name) {
  if (name == "acrylic") return kIorAcrylic;
  if (name == "resin") return kIorClearResin;
  throw Error(ErrorCode::kInvalidArgument, "material = '" + name + "': unknown (known: acrylic, resin)");
}

void LensSetup::validate() const {
  require(std::isfinite(lens_mm) && lens_mm > 0, "lens_mm", lens_mm, "must be > 0");
  require(facets >= 1 && facets <= 1024, "facets", facets, "must be in [1, 1024]");
  require(microfacets >= 1 && microfacets <= 64, "microfacets", microfacets, "must be in [1, 64]");
  require(std::isfinite(ior) && ior > 1.0 && ior < 4.0, "ior", ior, "must be in (1, 4)");
  require(std::isfinite(source_gap_mm) && source_gap_mm >= 0, "source_gap_mm", source_gap_mm, "must be >= 0");
  require(std::isfinite(base_thickness_mm) && base_thickness_mm > 0, "base_thickness_mm", base_thickness_mm,
          "must be > 0");
  require(std::isfinite(max_thickness_mm) && max_thickness_mm > base_thickness_mm, "max_thickness_mm",
          max_thickness_mm, "must be > base_thickness_mm");
  require(std::isfinite(eye_mm) && eye_mm > max_thickness_mm, "eye_mm", eye_mm,
          "must be above the lens (> max_thickness_mm)");
  require(std::isfinite(eye_dx_mm) && std::abs(eye_dx_mm) <= 10 * lens_mm, "eye_dx_mm", eye_dx_mm,
          "must be within 10 lens widths of the lens centre");
  require(std::isfinite(eye_dy_mm) && std::abs(eye_dy_mm) <= 10 * lens_mm, "eye_dy_mm", eye_dy_mm,
          "must be within 10 lens widths of the lens centre");
  require(std::isfinite(source_width_mm) && source_width_mm >= 0, "source_width_mm", source_width_mm,
          "must be >= 0 (0: from source_dpi or lens_mm)");
  require(std::isfinite(source_dpi) && source_dpi >= 0, "source_dpi", source_dpi, "must be >= 0");
  require(std::isfinite(search_fraction) && search_fraction > 0 && search_fraction <= 1, "search_fraction",
          search_fraction, "must be in (0, 1]");
}

double LensSetup::source_width_for(int width_px) const {
  require(width_px > 0, "source width_px", width_px, "must be > 0");
  if (source_width_mm > 0) return source_width_mm;
  if (source_dpi > 0) return width_px / source_dpi * 25.4;  // 25.4 mm per inch
  return lens_mm;
}

SourcePlacement place_source(const LensSetup& setup, int width_px, int height_px) {
  require(width_px > 0 && height_px > 0, "source image size", width_px, "must be non-empty");
  SourcePlacement p;
  p.width_px = width_px;
  p.height_px = height_px;
  p.pitch_mm = setup.source_width_for(width_px) / width_px;
  p.x0_mm = 0.5 * setup.lens_mm - 0.5 * p.width_mm();
  p.y_top_mm = 0.5 * setup.lens_mm + 0.5 * p.height_mm();
  return p;
}

}  // namespace appfab::lens
