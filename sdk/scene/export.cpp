// Scene export (appfab/scene/export.h): Mitsuba 3 XML and pbrt-v4 scene text.
#include "appfab/scene/export.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/xml_text.h"

namespace appfab::scene {
namespace {

// The shortest text that reads back as the same double (std::to_chars), as nlohmann writes JSON.
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Text inside an XML comment or after a pbrt '#': no "--", no line breaks.
std::string comment_safe(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  std::size_t p;
  while ((p = s.find("--")) != std::string::npos) s.replace(p, 2, "- -");
  return s;
}

// The mesh in scene units, moved so that the top centre of its bounding box is at the origin.
std::vector<std::array<double, 3>> placed(const SceneMesh& mesh, double scene_unit_mm) {
  std::array<double, 3> lo = mesh.vertices_mm.front(), hi = lo;
  for (const auto& v : mesh.vertices_mm)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  const std::array<double, 3> shift = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), hi[2]};
  std::vector<std::array<double, 3>> out;
  out.reserve(mesh.vertices_mm.size());
  for (const auto& v : mesh.vertices_mm)
    out.push_back({(v[0] - shift[0]) / scene_unit_mm, (v[1] - shift[1]) / scene_unit_mm,
                   (v[2] - shift[2]) / scene_unit_mm});
  return out;
}

struct Channels {
  std::vector<double> centres_nm, sigma_s, sigma_a, sigma_t, albedo;
};

Channels channels(const SceneMaterial& m) {
  Channels c;
  for (const auto& b : m.bands) {
    c.centres_nm.push_back(b.centre_nm);
    c.sigma_s.push_back(b.sigma_s_per_mm);
    c.sigma_a.push_back(b.sigma_a_per_mm);
    c.sigma_t.push_back(b.sigma_t_per_mm());
    c.albedo.push_back(b.albedo());
  }
  return c;
}

// The values written for one quantity: one per band (spectrum) or three at kRgbWavelengthsNm (rgb).
std::vector<double> sampled(const Channels& c, const std::vector<double>& v, ExportOptions::Colour colour) {
  if (colour == ExportOptions::Colour::kSpectrum) return v;
  std::vector<double> out;
  for (double w : kRgbWavelengthsNm) out.push_back(interpolate_bands(c.centres_nm, v, w));
  return out;
}

// A band spectrum with its end values repeated at kSpectrumMinNm and kSpectrumMaxNm.
std::pair<std::vector<double>, std::vector<double>> extended(const std::vector<double>& centres_nm,
                                                             const std::vector<double>& v) {
  std::vector<double> wl, val;
  if (centres_nm.front() > kSpectrumMinNm) wl.push_back(kSpectrumMinNm), val.push_back(v.front());
  wl.insert(wl.end(), centres_nm.begin(), centres_nm.end());
  val.insert(val.end(), v.begin(), v.end());
  if (centres_nm.back() < kSpectrumMaxNm) wl.push_back(kSpectrumMaxNm), val.push_back(v.back());
  return {wl, val};
}

// One Mitsuba 3 spectrally varying parameter: <spectrum> through the band centres or <rgb>.
std::string mitsuba_value(const std::vector<double>& centres_nm, const std::vector<double>& v,
                          ExportOptions::Colour colour, const std::string& name) {
  std::string out;
  if (colour == ExportOptions::Colour::kRgb) {
    out = "<rgb name=\"" + name + "\" value=\"" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + "\"/>";
  } else {
    std::ostringstream os;
    os << "<spectrum name=\"" << name << "\" value=\"";
    const auto [wl, val] = extended(centres_nm, v);
    for (std::size_t i = 0; i < val.size(); ++i) os << (i ? ", " : "") << num(wl[i]) << ":" << num(val[i]);
    os << "\"/>";
    out = os.str();
  }
  return out;
}

std::string pbrt_value(const Channels& c, const std::vector<double>& v, ExportOptions::Colour colour,
                       const std::string& name) {
  const std::vector<double> s = sampled(c, v, colour);
  std::ostringstream os;
  if (colour == ExportOptions::Colour::kRgb) {
    os << "\"rgb " << name << "\" [ " << num(s[0]) << " " << num(s[1]) << " " << num(s[2]) << " ]";
  } else {
    const auto [wl, val] = extended(c.centres_nm, s);
    os << "\"spectrum " << name << "\" [";
    for (std::size_t i = 0; i < val.size(); ++i) os << " " << num(wl[i]) << " " << num(val[i]);
    os << " ]";
  }
  return os.str();
}

// Geometry in scene units shared by both writers.
struct Layout {
  double half_side = 0, thickness = 0;  // slab, scene units
  double camera_height = 0, fov_deg = 0;
  double beam_height = 0, beam_cone_deg = 0;
};

Layout layout(const SceneMaterial& m, const ExportOptions& o) {
  Layout l;
  const double u = o.scene_unit_mm;
  l.half_side = 0.5 * o.slab_mm / u;
  l.thickness = m.slab_thickness_mm() / u;
  // The camera looks straight down (0 deg, the §3.4 camera) from far above: nearly orthographic.
  l.camera_height = 20.0 * std::max(o.view_mm, o.slab_mm) / u;
  l.fov_deg = 2.0 * std::atan(0.5 * o.view_mm / u / l.camera_height) * 180.0 / std::numbers::pi;
  // The fibre's disk: a spot far above whose cone lights a disk of beam_radius_mm at the surface.
  l.beam_height = l.camera_height;
  l.beam_cone_deg = std::atan(o.beam_radius_mm / u / l.beam_height) * 180.0 / std::numbers::pi;
  return l;
}

std::string header_lines(const SceneMaterial& m, const ExportOptions& o, const std::string& prefix) {
  std::ostringstream os;
  os << prefix << "appfab scene export: '" << comment_safe(m.name) << "', eta " << num(m.eta)
     << ", thickness "
     << (std::isinf(m.thickness_mm) ? std::string("semi-infinite") : num(m.thickness_mm) + " mm") << "\n";
  os << prefix << "units: 1 scene unit = " << num(o.scene_unit_mm)
     << " mm; coefficients per scene unit = per-mm values * " << num(o.scene_unit_mm) << "\n";
  os << prefix
     << "medium: the reduced sigma_s, sigma_a of spec section 3.3 with an isotropic phase function (g = 0)\n";
  os << prefix << "colour: "
     << (o.colour == ExportOptions::Colour::kRgb
             ? "RGB, band values interpolated linearly in wavelength at 610, 550, 465 nm"
             : "spectrum, piecewise linear through the band centres, end values held to 360 and 830 nm")
     << "\n";
  os << prefix << "light: "
     << (o.lighting == ExportOptions::Lighting::kBeam
             ? "a " + num(2 * o.beam_radius_mm) + " mm disk at normal incidence (the section 3.4 fibre)"
             : std::string("collimated at 45 deg incidence (the LEDs of eq. 3.6); camera at 0 deg"))
     << "\n";
  return os.str();
}

}  // namespace

void SceneMaterial::validate() const {
  require(std::isfinite(eta) && eta > 1 && eta <= 3, "eta", eta, "must be in (1, 3]");
  require(thickness_mm > 0, "thickness_mm", thickness_mm, "must be > 0 (or infinite)");
  require(!bands.empty(), "bands: the material has no bands");
  for (std::size_t i = 0; i < bands.size(); ++i) {
    const auto& b = bands[i];
    const std::string at = "bands[" + std::to_string(i) + "].";
    require(std::isfinite(b.centre_nm) && b.centre_nm > 0, at + "centre_nm", b.centre_nm, "must be > 0");
    if (i > 0)
      require(b.centre_nm > bands[i - 1].centre_nm, at + "centre_nm", b.centre_nm,
              "must be above the previous band's");
    require(std::isfinite(b.sigma_s_per_mm) && b.sigma_s_per_mm >= 0, at + "sigma_s_per_mm", b.sigma_s_per_mm,
            "must be finite and >= 0");
    require(std::isfinite(b.sigma_a_per_mm) && b.sigma_a_per_mm >= 0, at + "sigma_a_per_mm", b.sigma_a_per_mm,
            "must be finite and >= 0");
    require(b.sigma_t_per_mm() > 0, at + "sigma_t_per_mm", b.sigma_t_per_mm(), "must be > 0");
  }
}

double SceneMaterial::slab_thickness_mm() const {
  if (std::isfinite(thickness_mm)) return thickness_mm;
  double sigma_t_min = std::numeric_limits<double>::infinity();
  for (const auto& b : bands) sigma_t_min = std::min(sigma_t_min, b.sigma_t_per_mm());
  return kSemiInfiniteOpticalThickness / sigma_t_min;
}

SceneMaterial material_from_fit(const Measurement& m, const fit::MaterialFit& fit) {
  SceneMaterial s;
  s.name = m.sample;
  s.eta = m.eta;
  s.thickness_mm = m.thickness_mm;
  for (const auto& b : fit.bands) s.bands.push_back({b.centre_nm, b.sigma_s_per_mm(), b.sigma_a_per_mm()});
  s.validate();
  return s;
}

SceneMaterial material_from_recipe(const recipe::Recipe& r, const fit::PigmentSet& pigments, double eta) {
  SceneMaterial s;
  s.name = r.name;
  s.eta = eta;
  s.thickness_mm = r.thickness_mm;
  const std::vector<double> c = pigments.concentration_vector(r.concentrations);
  for (std::size_t b = 0; b < pigments.num_bands(); ++b) {
    const fit::MixedParameters p = pigments.mix(c, b);  // eq. 3.13
    s.bands.push_back({pigments.band_centres_nm[b], p.sigma_s_per_mm, p.sigma_a_per_mm});
  }
  s.validate();
  return s;
}

void ExportOptions::validate() const {
  require(std::isfinite(scene_unit_mm) && scene_unit_mm > 0, "scene_unit_mm", scene_unit_mm, "must be > 0");
  require(std::isfinite(beam_radius_mm) && beam_radius_mm > 0, "beam_radius_mm", beam_radius_mm,
          "must be > 0");
  require(std::isfinite(slab_mm) && slab_mm > 0, "slab_mm", slab_mm, "must be > 0");
  require(std::isfinite(view_mm) && view_mm > 0, "view_mm", view_mm, "must be > 0");
  require(width_px >= 1 && width_px <= 16384, "width_px", width_px, "must be in [1, 16384]");
  require(height_px >= 1 && height_px <= 16384, "height_px", height_px, "must be in [1, 16384]");
  require(samples_per_pixel >= 1 && samples_per_pixel <= (1 << 20), "samples_per_pixel", samples_per_pixel,
          "must be in [1, 2^20]");
  require(max_depth >= 1 && max_depth <= (1 << 20), "max_depth", max_depth, "must be in [1, 2^20]");
}

ExportOptions::Colour parse_colour(const std::string& name) {
  if (name == "spectrum") return ExportOptions::Colour::kSpectrum;
  if (name == "rgb") return ExportOptions::Colour::kRgb;
  throw Error(ErrorCode::kInvalidArgument, "colour = '" + name + "': expected spectrum or rgb");
}

ExportOptions::Lighting parse_lighting(const std::string& name) {
  if (name == "reflectance45") return ExportOptions::Lighting::kReflectance45;
  if (name == "beam") return ExportOptions::Lighting::kBeam;
  throw Error(ErrorCode::kInvalidArgument, "lighting = '" + name + "': expected reflectance45 or beam");
}

double interpolate_bands(const std::vector<double>& centres_nm, const std::vector<double>& values,
                         double lambda_nm) {
  require(!centres_nm.empty() && centres_nm.size() == values.size(),
          "interpolate_bands: centres and values must be non-empty and of one length");
  if (lambda_nm <= centres_nm.front()) return values.front();
  if (lambda_nm >= centres_nm.back()) return values.back();
  std::size_t i = 1;
  while (centres_nm[i] < lambda_nm) ++i;
  const double t = (lambda_nm - centres_nm[i - 1]) / (centres_nm[i] - centres_nm[i - 1]);
  return (1 - t) * values[i - 1] + t * values[i];
}

std::string mitsuba3_xml(const SceneMaterial& m, const ExportOptions& o, const SceneMesh* mesh,
                         const std::string& mesh_file) {
  m.validate();
  o.validate();
  if (mesh != nullptr) {
    mesh->validate();
    require(!mesh_file.empty(), "mitsuba3_xml: a mesh needs the name of its PLY file");
  }
  const Channels c = channels(m);
  const Layout l = layout(m, o);
  // The written samples: per band, or at the RGB wavelengths; albedo from the sampled coefficients.
  const std::vector<double> st = sampled(c, c.sigma_t, o.colour), ss = sampled(c, c.sigma_s, o.colour);
  const double st_max = *std::max_element(st.begin(), st.end());
  // Mitsuba 3 rejects RGB sigma_t components above 1: sigma_t / max with scale = max (per scene unit).
  std::vector<double> st_norm(st.size()), albedo(st.size());
  for (std::size_t i = 0; i < st.size(); ++i) {
    st_norm[i] = st[i] / st_max;
    albedo[i] = ss[i] / st[i];
  }
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!--\n" << header_lines(m, o, "  ") << "-->\n";
  x << "<scene version=\"3.0.0\">\n";
  x << "  <integrator type=\"volpath\">\n    <integer name=\"max_depth\" value=\"" << o.max_depth
    << "\"/>\n  </integrator>\n";
  x << "  <sensor type=\"perspective\">\n    <float name=\"fov\" value=\"" << num(l.fov_deg) << "\"/>\n"
    << "    <transform name=\"to_world\">\n      <lookat origin=\"0, 0, " << num(l.camera_height)
    << "\" target=\"0, 0, 0\" up=\"0, 1, 0\"/>\n    </transform>\n"
    << "    <sampler type=\"independent\">\n      <integer name=\"sample_count\" value=\""
    << o.samples_per_pixel << "\"/>\n    </sampler>\n"
    << "    <film type=\"hdrfilm\">\n      <integer name=\"width\" value=\"" << o.width_px
    << "\"/>\n      <integer name=\"height\" value=\"" << o.height_px << "\"/>\n"
    << "      <rfilter type=\"box\"/>\n    </film>\n  </sensor>\n";
  if (o.lighting == ExportOptions::Lighting::kBeam) {
    x << "  <emitter type=\"spot\">\n    <transform name=\"to_world\">\n      <lookat origin=\"0, 0, "
      << num(l.beam_height) << "\" target=\"0, 0, 0\" up=\"0, 1, 0\"/>\n    </transform>\n"
      << "    <float name=\"cutoff_angle\" value=\"" << num(l.beam_cone_deg) << "\"/>\n"
      << "    <float name=\"beam_width\" value=\"" << num(l.beam_cone_deg) << "\"/>\n"
      << "    <rgb name=\"intensity\" value=\"1\"/>\n  </emitter>\n";
  } else {
    const double s = std::sqrt(0.5);
    x << "  <emitter type=\"directional\">\n    <vector name=\"direction\" value=\"" << num(-s) << ", 0, "
      << num(-s) << "\"/>\n    <rgb name=\"irradiance\" value=\"1\"/>\n  </emitter>\n";
  }
  x << "  <medium type=\"homogeneous\" id=\"sample\">\n"
    << "    " << mitsuba_value(c.centres_nm, albedo, o.colour, "albedo") << "\n"
    << "    " << mitsuba_value(c.centres_nm, st_norm, o.colour, "sigma_t") << "\n"
    << "    <float name=\"scale\" value=\"" << num(st_max * o.scene_unit_mm) << "\"/>\n"
    << "    <boolean name=\"sample_emitters\" value=\"false\"/>\n"
    << "    <phase type=\"hg\">\n      <float name=\"g\" value=\"0\"/>\n    </phase>\n  </medium>\n";
  if (mesh == nullptr) {
    x << "  <shape type=\"cube\">\n    <transform name=\"to_world\">\n      <scale x=\"" << num(l.half_side)
      << "\" y=\"" << num(l.half_side) << "\" z=\"" << num(0.5 * l.thickness) << "\"/>\n      <translate z=\""
      << num(-0.5 * l.thickness) << "\"/>\n    </transform>\n";
  } else {
    x << "  <shape type=\"ply\">\n    <string name=\"filename\" value=\"" << xml_escape(mesh_file) << "\"/>\n"
      << "    <boolean name=\"face_normals\" value=\"true\"/>\n";
  }
  x << "    <bsdf type=\"dielectric\">\n      <float name=\"int_ior\" value=\"" << num(m.eta)
    << "\"/>\n      <float name=\"ext_ior\" value=\"1\"/>\n    </bsdf>\n"
    << "    <ref name=\"interior\" id=\"sample\"/>\n  </shape>\n";
  x << "</scene>\n";
  return x.str();
}

void SceneMesh::validate() const {
  require(!vertices_mm.empty() && !triangles.empty(), "mesh: no triangles");
  for (const auto& v : vertices_mm)
    require(std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]),
            "mesh: a vertex has a non-finite coordinate");
  for (const auto& t : triangles)
    for (std::uint32_t i : t)
      require(i < vertices_mm.size(), "mesh.triangles", double(i), "vertex index out of range");
}

std::string ply_binary(const SceneMesh& mesh, const ExportOptions& o) {
  mesh.validate();
  o.validate();
  std::ostringstream os;
  os << "ply\nformat binary_little_endian 1.0\ncomment appfab scene export, 1 unit = " << num(o.scene_unit_mm)
     << " mm\nelement vertex " << mesh.vertices_mm.size()
     << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << mesh.triangles.size()
     << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string out = os.str();
  static_assert(std::endian::native == std::endian::little, "PLY written as the host's little-endian floats");
  auto put = [&out](const auto& value) {
    const char* b = reinterpret_cast<const char*>(&value);
    out.append(b, sizeof value);
  };
  for (const auto& v : placed(mesh, o.scene_unit_mm))
    for (int k = 0; k < 3; ++k) put(static_cast<float>(v[k]));
  for (const auto& t : mesh.triangles) {
    put(static_cast<unsigned char>(3));
    for (std::uint32_t i : t) put(static_cast<std::int32_t>(i));
  }
  return out;
}

std::string pbrt_v4_scene(const SceneMaterial& m, const ExportOptions& o, const SceneMesh* mesh) {
  m.validate();
  o.validate();
  if (mesh != nullptr) mesh->validate();
  const Channels c = channels(m);
  const Layout l = layout(m, o);
  const double u = o.scene_unit_mm;
  std::vector<double> sa = c.sigma_a, ss = c.sigma_s;
  for (double& v : sa) v *= u;
  for (double& v : ss) v *= u;
  std::ostringstream p;
  p << header_lines(m, o, "# ");
  p << "LookAt 0 0 " << num(l.camera_height) << "  0 0 0  0 1 0\n";
  p << "Camera \"perspective\" \"float fov\" [ " << num(l.fov_deg) << " ]\n";
  p << "Sampler \"independent\" \"integer pixelsamples\" [ " << o.samples_per_pixel << " ]\n";
  p << "Integrator \"volpath\" \"integer maxdepth\" [ " << o.max_depth << " ]\n";
  p << "Film \"rgb\" \"integer xresolution\" [ " << o.width_px << " ] \"integer yresolution\" [ "
    << o.height_px << " ] \"string filename\" [ \"appfab.exr\" ]\n";
  p << "WorldBegin\n";
  if (o.lighting == ExportOptions::Lighting::kBeam) {
    p << "LightSource \"spot\" \"point3 from\" [ 0 0 " << num(l.beam_height)
      << " ] \"point3 to\" [ 0 0 0 ] \"float coneangle\" [ " << num(l.beam_cone_deg)
      << " ] \"float conedelta\" [ 0 ] \"rgb I\" [ 1 1 1 ]\n";
  } else {
    p << "LightSource \"distant\" \"point3 from\" [ 1 0 1 ] \"point3 to\" [ 0 0 0 ] \"rgb L\" [ 1 1 1 ]\n";
  }
  p << "MakeNamedMedium \"sample\" \"string type\" [ \"homogeneous\" ] "
    << pbrt_value(c, sa, o.colour, "sigma_a") << " " << pbrt_value(c, ss, o.colour, "sigma_s")
    << " \"float scale\" [ 1 ] \"float g\" [ 0 ]\n";
  p << "AttributeBegin\n  Material \"dielectric\" \"float eta\" [ " << num(m.eta) << " ]\n"
    << "  MediumInterface \"sample\" \"\"\n";
  p << "  Shape \"trianglemesh\" \"point3 P\" [ ";
  if (mesh == nullptr) {
    const double h = l.half_side, d = l.thickness;
    // The slab's 8 corners; 12 triangles wound counter-clockwise seen from outside (outward normals).
    const double xs[2] = {-h, h}, zs[2] = {-d, 0};
    for (int k = 0; k < 8; ++k)
      p << num(xs[k & 1]) << " " << num(xs[(k >> 1) & 1]) << " " << num(zs[(k >> 2) & 1]) << " ";
    p << "]\n    \"integer indices\" [ 4 5 7 4 7 6  0 2 3 0 3 1  0 1 5 0 5 4  2 6 7 2 7 3  0 4 6 0 6 2  1 3 "
         "7 1 7 5 ]\n";
  } else {
    for (const auto& v : placed(*mesh, u)) p << num(v[0]) << " " << num(v[1]) << " " << num(v[2]) << " ";
    p << "]\n    \"integer indices\" [";
    for (const auto& t : mesh->triangles) p << " " << t[0] << " " << t[1] << " " << t[2];
    p << " ]\n";
  }
  p << "AttributeEnd\n";
  return p.str();
}

}  // namespace appfab::scene
