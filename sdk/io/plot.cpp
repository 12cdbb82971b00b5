#include "appfab/io/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "appfab/core/error.h"
#include "appfab/io/atomic_file.h"
#include "appfab/io/xml_text.h"

namespace appfab {
namespace {

const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"};

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Tick positions for [lo, hi] in axis space (log10 values when log).
std::vector<double> ticks(double lo, double hi, bool log) {
  std::vector<double> t;
  if (log) {
    for (double e = std::ceil(lo); e <= std::floor(hi) + 1e-9; e += 1) t.push_back(e);
    if (t.size() < 2) t = {lo, hi};
    return t;
  }
  const double span = hi - lo;
  const double raw = span / 5;
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * mag) {
      step = m * mag;
      break;
    }
  }
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) t.push_back(v);
  return t;
}

}  // namespace

SvgPlot::SvgPlot(std::string title, std::string x_label, std::string y_label)
    : title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)) {}

void SvgPlot::add(PlotSeries series) {
  if (series.x.size() != series.y.size())
    throw Error(ErrorCode::kInvalidArgument, "plot series '" + series.label + "': x has " +
                                                 std::to_string(series.x.size()) + " points, y has " +
                                                 std::to_string(series.y.size()));
  if (!series.y_err.empty() && series.y_err.size() != series.y.size())
    throw Error(ErrorCode::kInvalidArgument,
                "plot series '" + series.label + "': y_err length differs from y");
  series_.push_back(std::move(series));
}

std::string SvgPlot::to_svg(int width_px, int height_px) const {
  auto tx = [&](double v) { return log_x_ ? (v > 0 ? std::log10(v) : NAN) : v; };
  auto ty = [&](double v) { return log_y_ ? (v > 0 ? std::log10(v) : NAN) : v; };
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (const auto& s : series_) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double x = tx(s.x[i]), y = ty(s.y[i]);
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      xlo = std::min(xlo, x), xhi = std::max(xhi, x), ylo = std::min(ylo, y), yhi = std::max(yhi, y);
    }
  }
  if (x_range_) xlo = tx(x_range_->first), xhi = tx(x_range_->second);
  if (y_range_) ylo = ty(y_range_->first), yhi = ty(y_range_->second);
  if (!std::isfinite(xlo) || !std::isfinite(ylo))
    throw Error(ErrorCode::kInvalidArgument, "plot '" + title_ + "' has no finite points to draw");
  if (xhi <= xlo) xhi = xlo + 1, xlo -= 1;
  if (yhi <= ylo)
    yhi = ylo + (ylo == 0 ? 1 : std::abs(ylo) * 0.1), ylo -= (ylo == 0 ? 1 : std::abs(ylo) * 0.1);
  if (!y_range_) {
    const double pad = 0.04 * (yhi - ylo);
    ylo -= pad, yhi += pad;
  }
  const double L = 80, R = 20, T = 40, B = 60;
  const double pw = width_px - L - R, ph = height_px - T - B;
  auto px = [&](double x) { return L + (x - xlo) / (xhi - xlo) * pw; };
  auto py = [&](double y) { return T + ph - (y - ylo) / (yhi - ylo) * ph; };

  std::ostringstream os;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_px << "\" height=\"" << height_px
     << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  os << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  os << "<text x=\"" << width_px / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">"
     << xml_escape(title_) << "</text>\n";
  if (shade_) {
    const double a = std::clamp(px(tx(shade_->lo)), L, L + pw), b = std::clamp(px(tx(shade_->hi)), L, L + pw);
    os << "<rect x=\"" << a << "\" y=\"" << T << "\" width=\"" << std::max(0.0, b - a) << "\" height=\"" << ph
       << "\" fill=\"#ffe9a8\"/>\n";
    os << "<text x=\"" << (a + b) / 2 << "\" y=\"" << T + 14 << "\" text-anchor=\"middle\" fill=\"#806000\">"
       << xml_escape(shade_->label) << "</text>\n";
  }
  os << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << pw << "\" height=\"" << ph
     << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double t : ticks(xlo, xhi, log_x_)) {
    os << "<line x1=\"" << px(t) << "\" y1=\"" << T + ph << "\" x2=\"" << px(t) << "\" y2=\"" << T + ph + 5
       << "\" stroke=\"black\"/><text x=\"" << px(t) << "\" y=\"" << T + ph + 18
       << "\" text-anchor=\"middle\">" << fmt(log_x_ ? std::pow(10, t) : t) << "</text>\n";
  }
  for (double t : ticks(ylo, yhi, log_y_)) {
    os << "<line x1=\"" << L - 5 << "\" y1=\"" << py(t) << "\" x2=\"" << L << "\" y2=\"" << py(t)
       << "\" stroke=\"black\"/><text x=\"" << L - 8 << "\" y=\"" << py(t) + 4 << "\" text-anchor=\"end\">"
       << fmt(log_y_ ? std::pow(10, t) : t) << "</text>\n";
  }
  os << "<text x=\"" << L + pw / 2 << "\" y=\"" << height_px - 15 << "\" text-anchor=\"middle\">"
     << xml_escape(x_label_) << "</text>\n";
  os << "<text transform=\"translate(18," << T + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
     << xml_escape(y_label_) << "</text>\n";
  os << "<clipPath id=\"plotarea\"><rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << pw << "\" height=\""
     << ph << "\"/></clipPath>\n<g clip-path=\"url(#plotarea)\">\n";
  int k = 0;
  for (const auto& s : series_) {
    const std::string color = s.color.empty() ? kPalette[k % 7] : s.color;
    if (s.markers) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const double x = tx(s.x[i]), y = ty(s.y[i]);
        if (!std::isfinite(x) || !std::isfinite(y)) continue;
        if (!s.y_err.empty()) {
          const double y0 = ty(s.y[i] - s.y_err[i]), y1 = ty(s.y[i] + s.y_err[i]);
          os << "<line x1=\"" << px(x) << "\" x2=\"" << px(x) << "\" y1=\""
             << py(std::isfinite(y0) ? y0 : ylo) << "\" y2=\"" << py(y1) << "\" stroke=\"" << color << "\"/>";
        }
        os << "<circle cx=\"" << px(x) << "\" cy=\"" << py(y) << "\" r=\"2.5\" fill=\"" << color << "\"/>\n";
      }
    } else {
      os << "<polyline fill=\"none\" stroke-width=\"1.6\" stroke=\"" << color << "\" points=\"";
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const double x = tx(s.x[i]), y = ty(s.y[i]);
        if (std::isfinite(x) && std::isfinite(y)) os << px(x) << ',' << py(y) << ' ';
      }
      os << "\"/>\n";
    }
    ++k;
  }
  os << "</g>\n";
  k = 0;
  for (const auto& s : series_) {
    const std::string color = s.color.empty() ? kPalette[k % 7] : s.color;
    const double y = T + 16 + 16 * k;
    os << "<line x1=\"" << L + pw - 150 << "\" x2=\"" << L + pw - 130 << "\" y1=\"" << y + 16 << "\" y2=\""
       << y + 16 << "\" stroke=\"" << color << "\" stroke-width=\"3\"/><text x=\"" << L + pw - 125
       << "\" y=\"" << y + 20 << "\">" << xml_escape(s.label) << "</text>\n";
    ++k;
  }
  os << "</svg>\n";
  return os.str();
}

void SvgPlot::write(const std::string& path, int width_px, int height_px) const {
  write_file_atomic(path, to_svg(width_px, height_px));
}

}  // namespace appfab
