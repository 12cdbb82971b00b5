// Multi-scale height optimisation (spec §4.3.5): heights from normals, alternating with facet
// orientation, then micro-facets.
//
// Contract
//   Facet level: facet (i, j) is the plane through (x_i, y_j, h_ij) with normal n_ij. The heights
//   minimise Σ over neighbouring facets of (plane_f − plane_g)² at the midpoint of their shared edge
//   (the over-constrained system of Papas et al. 2011) with the mean height fixed; the normal
//   equations are factored once (Eigen SimplicialLDLT) and reused. orient_and_integrate alternates
//   re-orientation (each facet's normal sends the eye ray through its centre at its current height
//   to its FPT's patch centre) with the height solve until the largest height change is below
//   tolerance_mm, then shifts the heights so that the lowest facet corner sits at
//   base_thickness_mm.
//   Micro level: micro-facet (a, b) of facet f aims at q_f + s_f·(c_ab − c_f): the patch is s_f
//   times the facet (the FPT scale). Per facet, the (m+1)² micro-facet corner heights minimise the
//   squared mismatch of every cell edge's height step with its micro-facet's normal, with the mean
//   pinned to the facet's centre height; one factorisation serves every facet. micro_iterations
//   alternate re-orientation at the new heights with this solve (nested iteration, §4.3.5). The
//   facet's lenslet is then sampled (bilinear in its corner grid) at its samples_per_facet² surface
//   samples (LensSurface), and the whole surface shifted so that its lowest sample is at
//   base_thickness_mm. Facets are independent: the jump between neighbours lies in the narrow
//   transition strip between their samples (surface.h).
//   Errors: Error(kInvalidArgument) for mismatched sizes; Error(kNumerical) when a facet's FPT
//   becomes unreachable or a solve fails.
#pragma once

#include <vector>

#include "appfab/lens/matching.h"
#include "appfab/lens/optics.h"
#include "appfab/lens/surface.h"

namespace appfab::lens {

// Heights (mean = mean_height_mm) from facet normals on an N×N grid of pitch facet_mm.
std::vector<double> integrate_facet_heights(int n, double facet_mm, const std::vector<Vec3>& normals,
                                            double mean_height_mm);

struct HeightOptions {
  int max_iterations = 30;
  double tolerance_mm = 1e-3;
  int micro_iterations = 3;
  int samples_per_facet = 0;  // surface samples per facet side (0: max(2, microfacets))
  // Transition strip / facet width of the surface (surface.h; 0: kTransitionFraction). The mill
  // mode (mill_mode.h) uses 1/samples_per_facet: a regular grid.
  double transition_fraction = 0;
  void validate() const;
};

struct HeightSummary {
  int iterations = 0;
  double last_change_mm = 0;
  bool converged = false;
};

// Facet centre (x, y) of facet (i, j), setup.h's frame.
void facet_centre(const LensSetup& setup, int i, int j, double* x_mm, double* y_mm);

HeightSummary orient_and_integrate(const LensSetup& setup, const std::vector<Fpt>& chosen,
                                   std::vector<double>* heights_mm, std::vector<Vec3>* normals,
                                   const HeightOptions& options);

// The micro-facet surface from facet heights/normals and the chosen FPTs.
LensSurface build_microfacet_surface(const LensSetup& setup, const std::vector<Fpt>& chosen,
                                     const std::vector<double>& heights_mm, const std::vector<Vec3>& normals,
                                     const HeightOptions& options);

}  // namespace appfab::lens
