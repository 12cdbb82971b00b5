// Variants of the source-optimised lens, spec §4.3.6 (rotations, pairings, multi-view with master
// directions), colour, the outer loop of Fig. 4.3 and the thickness budget (§4.5).
#include "appfab/lens/variants.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "appfab/core/error.h"
#include "appfab/core/parallel.h"
#include "appfab/core/progress.h"

namespace appfab::lens {

void VariantOptions::validate() const {
  design.validate();
  require(outer_iterations >= 1 && outer_iterations <= 20, "outer_iterations", outer_iterations,
          "must be in [1, 20]");
  require(candidates_per_master >= 0 && candidates_per_master <= 1024, "candidates_per_master",
          candidates_per_master, "must be in [0, 1024] (0: automatic)");
}

LensSetup view_setup(const LensSetup& setup, const LensView& v) {
  LensSetup s = setup;
  s.eye_dx_mm = v.eye_dx_mm;
  s.eye_dy_mm = v.eye_dy_mm;
  s.eye_mm = v.eye_mm;
  return s;
}

ImageF rotate_source(const ImageF& in, int rotation_deg) {
  require(rotation_deg == 0 || rotation_deg == 90 || rotation_deg == 180 || rotation_deg == 270,
          "rotation_deg", rotation_deg, "must be 0, 90, 180 or 270");
  if (rotation_deg == 0) return in;
  const int w = in.width, h = in.height, ch = in.channels;
  if (rotation_deg != 180)
    require(w == h, "rotated source width", w,
            "must equal its height (" + std::to_string(h) + ") to be turned by 90°");
  ImageF out(w, h, ch);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      for (int k = 0; k < ch; ++k) {
        // Counter-clockwise seen from above (row 0 at the largest y): the corner at the top right
        // moves to the top left, i.e. out(c, r) = in(W − 1 − r, c) for 90°.
        float v;
        if (rotation_deg == 90)
          v = in.at(w - 1 - r, c, k);
        else if (rotation_deg == 180)
          v = in.at(w - 1 - c, h - 1 - r, k);
        else
          v = in.at(r, h - 1 - c, k);
        out.at(c, r, k) = v;
      }
  return out;
}

std::vector<LensView> circular_cross_views(const LensSetup& setup, double inner_cone_deg, int target) {
  require(std::isfinite(inner_cone_deg) && inner_cone_deg > 0 && inner_cone_deg < 60, "inner_cone_deg",
          inner_cone_deg, "must be in (0, 60)");
  std::vector<LensView> v;
  LensView c;
  c.eye_dx_mm = setup.eye_dx_mm;
  c.eye_dy_mm = setup.eye_dy_mm;
  c.eye_mm = setup.eye_mm;
  c.target = target;
  v.push_back(c);
  // The cones' apex sits at the lens centre on its bottom plane; the eyes stay at eye height.
  const double r_inner = setup.eye_mm * std::tan(0.5 * inner_cone_deg * std::numbers::pi / 180);
  const double r_outer = setup.eye_mm * std::tan(inner_cone_deg * std::numbers::pi / 180);
  for (int k = 0; k < 8; ++k) {
    const bool inner = k % 2 == 0;
    const double a = k * std::numbers::pi / 4, r = inner ? r_inner : r_outer;
    LensView e = c;
    e.eye_dx_mm += r * std::cos(a);
    e.eye_dy_mm += r * std::sin(a);
    v.push_back(e);
  }
  return v;
}

ImageF channel_plane(const ImageF& image, int channel) {
  require(channel >= 0 && channel < image.channels, "channel", channel, "is not in the image");
  ImageF out(image.width, image.height, 1);
  for (std::size_t k = 0; k < out.data.size(); ++k)
    out.data[k] = image.data[k * image.channels + static_cast<std::size_t>(channel)];
  return out;
}

ImageF merge_planes(const std::vector<ImageF>& planes) {
  require(!planes.empty(), "merge_planes: at least one plane");
  const int ch = static_cast<int>(planes.size());
  if (ch == 1) return planes[0];
  ImageF out(planes[0].width, planes[0].height, ch);
  for (int k = 0; k < ch; ++k) {
    require(planes[k].width == out.width && planes[k].height == out.height && planes[k].channels == 1,
            "merge_planes: planes of one size needed");
    for (std::size_t i = 0; i < planes[k].data.size(); ++i)
      out.data[i * ch + static_cast<std::size_t>(k)] = planes[k].data[i];
  }
  return out;
}

double image_psnr_db(const ImageF& a, const ImageF& b) {
  require(a.channels == b.channels, "image_psnr_db: channel counts differ (" + std::to_string(a.channels) +
                                        " vs " + std::to_string(b.channels) + ")");
  if (a.channels == 1) return psnr_db(a, b);
  // The MSE over all channels: the mean of the channels' MSE.
  double mse = 0;
  for (int k = 0; k < a.channels; ++k) {
    const double p = psnr_db(channel_plane(a, k), channel_plane(b, k));
    mse += std::isfinite(p) ? std::pow(10.0, -p / 10) : 0.0;
  }
  mse /= a.channels;
  return mse == 0 ? std::numeric_limits<double>::infinity() : -10.0 * std::log10(mse);
}

double image_ssim(const ImageF& a, const ImageF& b) {
  require(a.channels == b.channels, "image_ssim: channel counts differ (" + std::to_string(a.channels) +
                                        " vs " + std::to_string(b.channels) + ")");
  if (a.channels == 1) return ssim(a, b);
  double s = 0;
  for (int k = 0; k < a.channels; ++k) s += ssim(channel_plane(a, k), channel_plane(b, k));
  return s / a.channels;
}

SimulateResult simulate_lens_view(const LensSurface& surface, const LensView& v, const ImageF& source,
                                  const SimulateOptions& options) {
  LensSurface seen = surface;
  seen.setup = view_setup(surface.setup, v);
  const ImageF turned = rotate_source(source, v.rotation_deg);
  if (turned.channels == 1) return simulate_view(seen, turned, options);
  SimulateResult r;
  std::vector<ImageF> planes;
  for (int k = 0; k < turned.channels; ++k) {
    SimulateResult c = simulate_view(seen, channel_plane(turned, k), options);
    r.lost_fraction = c.lost_fraction;  // the same rays for every channel
    planes.push_back(std::move(c.view));
  }
  r.view = merge_planes(planes);
  return r;
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string frac(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

bool same_eye(const LensView& a, const LensView& b) {
  return a.eye_dx_mm == b.eye_dx_mm && a.eye_dy_mm == b.eye_dy_mm && a.eye_mm == b.eye_mm;
}

// The views that share one eye, and the matching of their pairs (one pair per view and channel).
struct EyeGroup {
  LensSetup setup;
  std::vector<int> views;
  MatchResult match;
};

// A candidate FPT of a multi-view lens: found by master eye `group` at source point `master`.
struct MasterFpt {
  int group = 0;
  Fpt master;
};

class VariantDesigner {
 public:
  VariantDesigner(const LensSetup& setup, const std::vector<ImageF>& sources,
                  const std::vector<ImageF>& targets, const std::vector<LensView>& views,
                  const VariantOptions& options)
      : setup_(setup), views_(views), options_(options) {
    setup.validate();
    options.validate();
    check_inputs(sources, targets);
    channels_ = sources[0].channels;
    // The source planes each view sees (turned, per channel) and the target planes.
    planes_.resize(views.size());
    for (std::size_t v = 0; v < views.size(); ++v) {
      const ImageF turned =
          rotate_source(sources[static_cast<std::size_t>(views[v].source)], views[v].rotation_deg);
      for (int k = 0; k < channels_; ++k) planes_[v].push_back(channel_plane(turned, k));
    }
    target_planes_.resize(targets.size());
    for (std::size_t t = 0; t < targets.size(); ++t)
      for (int k = 0; k < channels_; ++k) target_planes_[t].push_back(channel_plane(targets[t], k));
    for (std::size_t v = 0; v < views.size(); ++v) {
      auto g = std::find_if(groups_.begin(), groups_.end(), [&](const EyeGroup& e) {
        return same_eye(views[static_cast<std::size_t>(e.views[0])], views[v]);
      });
      if (g == groups_.end()) {
        groups_.push_back({view_setup(setup, views[v]), {}, {}});
        g = groups_.end() - 1;
      }
      g->views.push_back(static_cast<int>(v));
    }
  }

  VariantResult run() {
    const ThicknessOptions& th = options_.design.thickness;
    LensSetup cur = setup_;
    ThicknessSummary ts;
    ts.base_thickness_mm = cur.base_thickness_mm;
    ts.search_fraction = cur.search_fraction;
    double thinnest = std::numeric_limits<double>::infinity();
    LensSetup thinnest_setup = cur;
    double floor_base = th.min_base_mm;
    bool rematch = true;
    double matching_s = 0, prev_base = 0, prev_needed = 0;
    // Then search window: flatter lenslets, fewer patches to choose from (to 0.001, as printed).
    auto narrow_window = [&] {
      if (cur.search_fraction <= th.min_search_fraction + 1e-12) return false;
      cur.search_fraction =
          std::max(th.min_search_fraction, std::round(cur.search_fraction * th.shrink * 1000) / 1000);
      rematch = true;
      prev_base = 0;  // a new window: a new thickness(base)
      return true;
    };
    for (int attempt = 1; attempt <= th.max_attempts; ++attempt) {
      if (rematch) {
        const auto t0 = std::chrono::steady_clock::now();
        match_groups(cur);
        matching_s += seconds_since(t0);
        rematch = false;
      }
      VariantResult r;
      try {
        r = rounds(cur);
      } catch (const Error& e) {
        // A thinner base may leave a facet without a reachable patch: stop lowering it.
        if (e.code() != ErrorCode::kNumerical || attempt == 1) throw;
        const double good = ts.base_thickness_mm, bad = cur.base_thickness_mm;
        floor_base = bad + 0.01;
        if (good - bad > 1.0) {  // bisect between the last base that reached every patch and this one
          cur.base_thickness_mm = std::floor(50.0 * (good + bad)) / 100.0;
          continue;
        }
        cur.base_thickness_mm = good;
        floor_base = good;
        if (narrow_window()) continue;
        break;
      }
      const double needed = r.design.surface.max_z();
      if (attempt == 1) ts.needed_first_mm = needed;
      ts.attempts = attempt;
      if (needed <= cur.max_thickness_mm) {
        if (cur.base_thickness_mm != setup_.base_thickness_mm)
          ts.gave_up.push_back("base_thickness_mm " + mm(setup_.base_thickness_mm) + " -> " +
                               mm(cur.base_thickness_mm));
        if (cur.search_fraction != setup_.search_fraction)
          ts.gave_up.push_back("search_fraction " + frac(setup_.search_fraction) + " -> " +
                               frac(cur.search_fraction));
        ts.base_thickness_mm = cur.base_thickness_mm;
        ts.search_fraction = cur.search_fraction;
        r.design.thickness = ts;
        r.design.setup = cur;
        r.design.seconds["matching"] = matching_s;
        return r;
      }
      if (needed < thinnest) {
        thinnest = needed;
        thinnest_setup = cur;
      }
      if (!th.automatic) {
        throw Error(
            ErrorCode::kInvalidArgument,
            "max_thickness_mm = " + mm(cur.max_thickness_mm) + ": the lens needs " + mm(needed) +
                " mm (automatic thickness budget off; raise max_thickness_mm, lower base_thickness_mm, "
                "or narrow search_fraction)");
      }
      ts.base_thickness_mm = cur.base_thickness_mm;
      if (cur.base_thickness_mm > std::max(floor_base, th.min_base_mm) + 1e-9) {
        // Give up base first: the same patches, the whole lens lower. The relief grows as the slab
        // thins, so the thickness falls by less than the base: step by the secant of
        // thickness(base) over the last two bases (slope 1 at first), and 1 % further.
        double slope = 1.0;
        if (prev_base > cur.base_thickness_mm)
          slope = std::clamp((prev_needed - needed) / (prev_base - cur.base_thickness_mm), 0.05, 1.0);
        prev_base = cur.base_thickness_mm;
        prev_needed = needed;
        // (to 0.01 mm below, so that the error's suggestion, printed to 0.01 mm, is the design made.)
        cur.base_thickness_mm = std::max(
            std::max(floor_base, th.min_base_mm),
            std::floor((cur.base_thickness_mm - 1.01 * (needed - cur.max_thickness_mm) / slope) * 100) / 100 -
                0.01);
        continue;
      }
      if (narrow_window()) continue;
      break;
    }
    // The thinnest design tried fits a budget of its thickness, made with its base and window.
    const double smallest = std::ceil(thinnest * 100.0 - 1e-9) / 100.0;
    throw Error(ErrorCode::kInvalidArgument,
                "max_thickness_mm = " + mm(setup_.max_thickness_mm) + ": the lens needs " +
                    mm(ts.needed_first_mm) + " mm; lowering base_thickness_mm to " +
                    mm(cur.base_thickness_mm) + " and narrowing search_fraction to " +
                    frac(cur.search_fraction) + " (" + std::to_string(ts.attempts) +
                    " designs) did not fit it; the smallest budget that works: " + "max_thickness_mm = " +
                    mm(smallest) + " with base_thickness_mm = " + mm(thinnest_setup.base_thickness_mm) +
                    ", search_fraction = " + frac(thinnest_setup.search_fraction));
  }

 private:
  void check_inputs(const std::vector<ImageF>& sources, const std::vector<ImageF>& targets) const {
    require(!views_.empty(), "views: at least one view is needed");
    require(!sources.empty(), "sources: at least one source image is needed");
    require(!targets.empty(), "targets: at least one target image is needed");
    for (std::size_t k = 0; k < sources.size(); ++k) {
      require(!sources[k].empty(), "source " + std::to_string(k) + ": empty image");
      require(sources[k].channels == 1 || sources[k].channels == 3,
              "source " + std::to_string(k) + " channels", sources[k].channels,
              "must be 1 (gray) or 3 (colour)");
      require_same_size("source", k, sources[k], sources[0]);
      require(sources[k].channels == sources[0].channels,
              "source " + std::to_string(k) + ": gray and colour images cannot be mixed");
    }
    for (std::size_t k = 0; k < targets.size(); ++k) {
      require(!targets[k].empty(), "target " + std::to_string(k) + ": empty image");
      require(targets[k].channels == sources[0].channels,
              "target " + std::to_string(k) + ": gray and colour images cannot be mixed (" +
                  std::to_string(targets[k].channels) + " vs the sources' " +
                  std::to_string(sources[0].channels) + " channels)");
      require_same_size("target", k, targets[k], targets[0]);
    }
    std::vector<bool> shown(targets.size(), false);
    for (std::size_t v = 0; v < views_.size(); ++v) {
      const LensView& w = views_[v];
      const std::string name = "view " + std::to_string(v);
      require(w.source >= 0 && w.source < static_cast<int>(sources.size()), name + " source", w.source,
              "is not one of the " + std::to_string(sources.size()) + " sources");
      require(w.target >= 0 && w.target < static_cast<int>(targets.size()), name + " target", w.target,
              "is not one of the " + std::to_string(targets.size()) + " targets");
      require(w.rotation_deg == 0 || w.rotation_deg == 90 || w.rotation_deg == 180 || w.rotation_deg == 270,
              name + " rotation_deg", w.rotation_deg, "must be 0, 90, 180 or 270");
      if (w.rotation_deg % 180 != 0)
        require(sources[static_cast<std::size_t>(w.source)].width ==
                    sources[static_cast<std::size_t>(w.source)].height,
                name + ": a source turned by 90° must be square, width",
                sources[static_cast<std::size_t>(w.source)].width,
                "!= height " + std::to_string(sources[static_cast<std::size_t>(w.source)].height));
      require(std::isfinite(w.eye_mm) && w.eye_mm > setup_.max_thickness_mm, name + " eye_mm", w.eye_mm,
              "must be above the lens (> max_thickness_mm = " + mm(setup_.max_thickness_mm) + ")");
      try {
        view_setup(setup_, w).validate();
      } catch (const Error& e) {
        throw Error(ErrorCode::kInvalidArgument, name + ": " + e.what());
      }
      for (std::size_t u = 0; u < v; ++u)
        require(!(same_eye(views_[u], w) && views_[u].rotation_deg == w.rotation_deg &&
                  views_[u].source == w.source),
                name + ": the same eye, source and rotation as view " + std::to_string(u) +
                    " (one lens shows one image there)");
      shown[static_cast<std::size_t>(w.target)] = true;
    }
    for (std::size_t t = 0; t < targets.size(); ++t)
      require(shown[t], "target " + std::to_string(t) + ": no view shows it (" +
                            std::to_string(targets.size()) + " targets for " + std::to_string(views_.size()) +
                            " views)");
  }

  // Where the eye looks through the flat lens's centre at the base: the search window's centre.
  static void window_shift(const LensSetup& s, double* dx, double* dy) {
    const double c = 0.5 * s.lens_mm;
    double qx = c, qy = c, tr;
    if (!trace_to_source(eye_position(s), Vec3(c, c, s.base_thickness_mm), Vec3(0, 0, 1), s, false, &qx, &qy,
                         &tr))
      qx = c, qy = c;
    *dx = qx - c;
    *dy = qy - c;
  }

  void match_groups(const LensSetup& cur) {
    for (EyeGroup& g : groups_) {
      g.setup = view_setup(cur, views_[static_cast<std::size_t>(g.views[0])]);
      MatchingOptions mo = options_.design.matching;
      window_shift(g.setup, &mo.window_dx_mm, &mo.window_dy_mm);
      std::vector<MatchPair> pairs;
      for (int v : g.views)
        for (int k = 0; k < channels_; ++k)
          pairs.push_back({&planes_[static_cast<std::size_t>(v)][static_cast<std::size_t>(k)],
                           &target_planes_[static_cast<std::size_t>(
                               views_[static_cast<std::size_t>(v)].target)][static_cast<std::size_t>(k)]});
      g.match = match_pairs(g.setup, pairs, mo);
    }
  }

  // M_d of group g's pairs for facet f's tiles against the patch centred at (qx, qy), scale s.
  double group_score(const EyeGroup& g, int f, double qx, double qy, double s) const {
    const int n = setup_.facets, p = g.match.tile_px, i = f % n, j = f / n;
    const ImageF& any = planes_[static_cast<std::size_t>(g.views[0])][0];
    const SourcePlacement place = place_source(g.setup, any.width, any.height);
    const double pitch_px = g.setup.facet_mm() * s / p / place.pitch_mm;
    const double x0 = place.col_of(qx) + 0.5 - 0.5 * p * pitch_px;
    const double y0 = place.row_of(qy) + 0.5 - 0.5 * p * pitch_px;
    double total = 0;
    std::size_t pair = 0;
    for (int v : g.views)
      for (int k = 0; k < channels_; ++k, ++pair) {
        const ImageF patch = resample_area(planes_[static_cast<std::size_t>(v)][static_cast<std::size_t>(k)],
                                           x0, y0, pitch_px, pitch_px, p, p, 0.0f);
        const ImageF& t = g.match.targets[pair];
        for (int r = 0; r < p; ++r)
          for (int c = 0; c < p; ++c) {
            const double d = static_cast<double>(t.at(i * p + c, j * p + r)) - patch.at(c, r);
            total += d * d;
          }
      }
    return total;
  }

  // The FPT lists for the reference eye (group 0) from every master's candidates, scored over all
  // views with the facets at `heights` (§4.3.6).
  MatchResult merge_masters(const std::vector<double>& heights) const {
    const int n = setup_.facets;
    const std::size_t nf = static_cast<std::size_t>(n) * n;
    MatchResult m;
    m.facets = n;
    m.tile_px = groups_[0].match.tile_px;
    m.target = groups_[0].match.target;
    m.targets = groups_[0].match.targets;
    m.lists.assign(nf, {});
    std::size_t pairs_total = 0;
    for (const EyeGroup& g : groups_) {
      m.scores_evaluated += g.match.scores_evaluated;
      pairs_total += g.match.targets.size();
    }
    const int keep = options_.design.matching.keep;
    const int per_master = options_.candidates_per_master > 0
                               ? options_.candidates_per_master
                               : std::max(4, keep / static_cast<int>(groups_.size()));
    const double accept =
        options_.design.matching.accept_mse * m.tile_px * m.tile_px * static_cast<double>(pairs_total);
    std::vector<Vec3> eyes;
    for (const EyeGroup& g : groups_) eyes.push_back(eye_position(g.setup));
    std::atomic<std::size_t> next{0};
    Progress progress("lens: multi-view scoring", nf);
    auto worker = [&]() {
      std::vector<std::pair<Fpt, double>> cands;
      for (std::size_t f; (f = next.fetch_add(1)) < nf;) {
        double xc, yc;
        facet_centre(setup_, static_cast<int>(f % n), static_cast<int>(f / n), &xc, &yc);
        const Vec3 p(xc, yc, heights[f]);
        cands.clear();
        for (std::size_t gi = 0; gi < groups_.size(); ++gi) {
          const auto& list = groups_[gi].match.lists[f];
          for (std::size_t c = 0; c < list.size() && static_cast<int>(c) < per_master; ++c) {
            const Fpt& q = list[c];
            Vec3 nn;
            if (!facet_normal(eyes[gi], p, q.qx_mm, q.qy_mm, groups_[gi].setup, &nn)) continue;
            double total = q.score;  // the master's own views (M_d + M_s)
            Fpt ref = q;
            bool ok = true;
            for (std::size_t g2 = 0; g2 < groups_.size() && ok; ++g2) {
              if (g2 == gi) continue;
              double qx, qy, tr;
              if (!trace_to_source(eyes[g2], p, nn, groups_[g2].setup, false, &qx, &qy, &tr)) {
                ok = false;
                break;
              }
              total += group_score(groups_[g2], static_cast<int>(f), qx, qy, q.scale);
              if (g2 == 0) ref.qx_mm = static_cast<float>(qx), ref.qy_mm = static_cast<float>(qy);
            }
            if (!ok) continue;
            ref.score = static_cast<float>(total);
            cands.emplace_back(ref, total);
          }
        }
        std::stable_sort(cands.begin(), cands.end(),
                         [](const auto& a, const auto& b) { return a.second < b.second; });
        auto& out = m.lists[f];
        for (const auto& [fpt, total] : cands) {
          if (static_cast<int>(out.size()) >= keep || total > cands.front().second + accept) break;
          out.push_back(fpt);
        }
        progress.advance();
      }
    };
    run_on_threads(options_.design.matching.threads, worker);
    progress.finish();
    return m;
  }

  // Simulate every view of the lens and compare it with its target.
  std::vector<ViewResult> simulate_views(const DesignResult& d) const {
    std::vector<ViewResult> out;
    SimulateOptions so = options_.design.simulate;
    so.width_px = d.match.target.width;
    so.height_px = d.match.target.height;
    for (std::size_t v = 0; v < views_.size(); ++v) {
      ViewResult vr;
      vr.view = views_[v];
      LensSurface seen = d.surface;
      seen.setup = view_setup(d.surface.setup, views_[v]);
      std::vector<ImageF> planes, tplanes;
      double lost = 0;
      for (int k = 0; k < channels_; ++k) {
        SimulateResult s = simulate_view(seen, planes_[v][static_cast<std::size_t>(k)], so);
        lost = s.lost_fraction;
        planes.push_back(std::move(s.view));
        const ImageF& t =
            target_planes_[static_cast<std::size_t>(views_[v].target)][static_cast<std::size_t>(k)];
        tplanes.push_back(resample_area(t, 0, 0, static_cast<double>(t.width) / so.width_px,
                                        static_cast<double>(t.height) / so.height_px, so.width_px,
                                        so.height_px));
      }
      vr.image = merge_planes(planes);
      vr.target = merge_planes(tplanes);
      vr.lost_fraction = lost;
      vr.psnr_db = image_psnr_db(vr.image, vr.target);
      vr.ssim = image_ssim(vr.image, vr.target);
      out.push_back(std::move(vr));
    }
    return out;
  }

  static double mean_psnr(const std::vector<ViewResult>& v) {
    double s = 0;
    for (const ViewResult& r : v) s += std::isfinite(r.psnr_db) ? r.psnr_db : 999.0;
    return s / static_cast<double>(v.size());
  }

  // The lens at set-up `cur`, with the outer loop when there are several eyes.
  VariantResult rounds(const LensSetup& cur) const {
    const LensSetup ref = view_setup(cur, views_[0]);
    const std::size_t nf = static_cast<std::size_t>(cur.facets) * cur.facets;
    VariantResult best;
    const bool multi_eye = groups_.size() > 1;
    const int max_rounds = multi_eye ? options_.outer_iterations : 1;
    std::vector<double> heights(nf, cur.base_thickness_mm);
    for (int round = 1; round <= max_rounds; ++round) {
      auto t0 = std::chrono::steady_clock::now();
      MatchResult m = multi_eye ? merge_masters(heights) : groups_[0].match;
      const double scoring_s = multi_eye ? seconds_since(t0) : 0.0;
      for (std::size_t f = 0; f < nf; ++f)
        if (m.lists[f].empty())
          throw Error(ErrorCode::kNumerical,
                      "facet (" + std::to_string(f % cur.facets) + ", " + std::to_string(f / cur.facets) +
                          "): no patch serves every view (search_fraction = " + frac(cur.search_fraction) +
                          ")");
      VariantResult r;
      r.design =
          design_from_match(ref, std::move(m), nullptr, options_.design, round > 1 ? &heights : nullptr);
      if (multi_eye) r.design.seconds["multi_view_scoring"] = scoring_s;
      t0 = std::chrono::steady_clock::now();
      r.views = simulate_views(r.design);
      const double mean = mean_psnr(r.views);
      r.round_mean_psnr_db = best.round_mean_psnr_db;
      r.round_mean_psnr_db.push_back(mean);
      r.rounds_kept = round;
      finish_view0(&r);
      r.design.seconds["simulate"] = seconds_since(t0);
      if (round > 1 && !(mean > mean_psnr(best.views))) {
        best.round_mean_psnr_db = r.round_mean_psnr_db;  // the round that did not gain is recorded
        break;
      }
      heights = r.design.facet_heights_mm;
      best = std::move(r);
    }
    return best;
  }

  // design.view/psnr/ssim/mosaic: view 0's, as design_lens has always reported them.
  void finish_view0(VariantResult* r) const {
    DesignResult& d = r->design;
    const ViewResult& v0 = r->views[0];
    d.view = v0.image;
    d.psnr_db = v0.psnr_db;
    d.ssim = v0.ssim;
    std::vector<ImageF> mosaic;
    const LensSetup ref = view_setup(d.surface.setup, views_[0]);
    for (int k = 0; k < channels_; ++k)
      mosaic.push_back(patch_mosaic(ref, planes_[0][static_cast<std::size_t>(k)], d.chosen, d.match.tile_px));
    d.mosaic = merge_planes(mosaic);
    d.mosaic_psnr_db = image_psnr_db(d.mosaic, v0.target);
  }

  LensSetup setup_;
  std::vector<LensView> views_;
  VariantOptions options_;
  int channels_ = 1;
  std::vector<std::vector<ImageF>> planes_;         // [view][channel]: the source as the view sees it
  std::vector<std::vector<ImageF>> target_planes_;  // [target][channel]
  std::vector<EyeGroup> groups_;
};

}  // namespace

VariantResult design_variant_lens(const LensSetup& setup, const std::vector<ImageF>& sources,
                                  const std::vector<ImageF>& targets, const std::vector<LensView>& views,
                                  const VariantOptions& options) {
  VariantDesigner d(setup, sources, targets, views, options);
  return d.run();
}

}  // namespace appfab::lens
