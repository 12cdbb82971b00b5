// Refraction through the lens slab: Snell's law, the facet orientation that sends an eye ray to a
// source point (spec §4.3.3, eq. 4.2), and the forward trace used by the simulator (§4.2).
//
// Contract
//   Directions are unit vectors of propagation; normals are unit and point out of the lens (up,
//   n_z > 0). Lengths in mm in the frame of setup.h. Functions return false (never throw) when
//   no physical path exists: total internal reflection, a ray that would have to bend by more
//   than refraction allows, or a point outside the lens footprint; outputs are then unspecified.
//   The slab path from a top-surface point P at height z = depth_mm > 0 goes straight through the
//   glass to the flat bottom z = 0, refracts into air and crosses the gap to z = −gap_mm.
#pragma once

#include <Eigen/Core>

#include "appfab/lens/setup.h"

namespace appfab::lens {

using Vec3 = Eigen::Vector3d;

// Snell's law in vector form: d (unit, propagation) meets a surface with unit normal n pointing
// into the incident medium (n·d < 0) going from index eta_from to eta_to; *t is the refracted
// unit direction. False on total internal reflection or when n·d ≥ 0.
bool refract(const Vec3& d, const Vec3& n, double eta_from, double eta_to, Vec3* t);

// Unpolarised Fresnel power transmittance (1 − (R_s + R_p)/2) for a ray meeting the interface at
// incidence cosine cos_i (> 0) from eta_from into eta_to; 0 on total internal reflection.
double fresnel_transmittance(double cos_i, double eta_from, double eta_to);

// The glass direction (unit, t_z < 0) of the path from a top point at height depth_mm to a source
// point displaced by (dx_mm, dy_mm) horizontally: it refracts at the flat bottom and crosses the gap
// (solved by bisection on the glass angle; exact when gap_mm = 0). False when the displacement
// needs a grazing exit (no solution below the critical angle).
bool slab_direction(double depth_mm, double gap_mm, double ior, double dx_mm, double dy_mm, Vec3* t);

// eq. 4.2, generalised to 3-D (the refraction half-vector, Walter et al. 2009): the outward facet
// normal at top point p that refracts the eye ray (eye → p) into the glass direction which reaches
// source point (qx_mm, qy_mm) on z = −gap. n ∝ (1·i − η·t). False when unreachable (i·t ≤ 1/η).
bool facet_normal(const Vec3& eye, const Vec3& p, double qx_mm, double qy_mm, const LensSetup& setup,
                  Vec3* n);

// The forward path: the eye ray through top point p with outward normal n refracts into the slab,
// leaves the bottom (which it must reach inside the lens footprint) and lands on the source plane at
// (*qx_mm, *qy_mm). *transmittance is the product of the two Fresnel transmittances when `fresnel`,
// else 1. False when the ray is reflected totally or leaves through a side.
bool trace_to_source(const Vec3& eye, const Vec3& p, const Vec3& n, const LensSetup& setup, bool fresnel,
                     double* qx_mm, double* qy_mm, double* transmittance);

// The part of that path below the top surface: from p along the glass direction t (unit, t_z < 0)
// to the bottom, out into air and across the gap; *transmittance is the bottom's Fresnel
// transmittance when `fresnel`, else 1. False as trace_to_source.
bool glass_to_source(const Vec3& p, const Vec3& t, const LensSetup& setup, bool fresnel, double* qx_mm,
                     double* qy_mm, double* transmittance);

// The eye position of setup.h: (lens_mm/2 + eye_dx_mm, lens_mm/2 + eye_dy_mm, eye_mm).
Vec3 eye_position(const LensSetup& setup);

}  // namespace appfab::lens
