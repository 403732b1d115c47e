#include "segue/plot/svg_chart.h"

#include "segue/base/markup.h"

#include <algorithm>
#include <cstdio>

namespace segue {

namespace {
const std::vector<std::string> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000"};

std::string esc(const std::string& s) { return markup_escape(s); }

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string tick_label(double v) {
  char b[32];
  if (v != 0 && (std::fabs(v) >= 1e5 || std::fabs(v) < 1e-3))
    std::snprintf(b, sizeof b, "%.2g", v);
  else
    std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// Ticks 1, 2, 5 x 10^k covering [lo, hi] with about `want` steps.
std::vector<double> nice_ticks(double lo, double hi, int want) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / want, p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p, step = (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) t.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

struct Frame {
  double x0, x1, y0, y1;      // data range
  double px0, px1, py0, py1;  // plot area in pixels (py0 top)
  double X(double x) const { return px0 + (x - x0) / (x1 - x0) * (px1 - px0); }
  double Y(double y) const { return py1 - (y - y0) / (y1 - y0) * (py1 - py0); }
};

std::string header(const ChartOptions& o) {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(o.width) + "\" height=\"" +
      std::to_string(o.height) + "\" viewBox=\"0 0 " + std::to_string(o.width) + " " + std::to_string(o.height) +
      "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!o.title.empty())
    s += "<text x=\"" + num(o.width / 2.0) + "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">" + esc(o.title) + "</text>\n";
  return s;
}
}  // namespace

bool curve_style_from_name(const std::string& n, CurveStyle& out) {
  if (n == "lines")
    out = CurveStyle::Lines;
  else if (n == "steps")
    out = CurveStyle::Steps;
  else if (n == "smooth" || n == "smoothed")
    out = CurveStyle::Smoothed;
  else if (n == "points")
    out = CurveStyle::Points;
  else
    return false;
  return true;
}

// Long: ranges, axes, ticks, series and legend written in SVG's painting order into one string.
std::string line_chart_svg(const std::vector<Series>& series, const ChartOptions& o) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (std::isfinite(o.marker_y)) {
    y0 = std::min(y0, o.marker_y);
    y1 = std::max(y1, o.marker_y);
  }
  if (x0 > x1) x0 = 0, x1 = 1;
  if (y0 > y1) y0 = 0, y1 = 1;
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) y1 = y0 + 1;
  const double pad = 0.04 * (y1 - y0);
  y1 += pad;
  if (y0 != 0) y0 -= pad;
  const auto xt = nice_ticks(x0, x1, 10), yt = nice_ticks(y0, y1, 6);
  std::size_t longest = 0;
  for (const auto& sr : series) longest = std::max(longest, sr.label.size());
  const double legend = series.size() > 1 ? std::min(360.0, 6.6 * static_cast<double>(longest) + 46) : 0;
  const Frame F{x0, x1, y0, y1, 70, o.width - 20.0 - legend, o.title.empty() ? 15.0 : 40.0, o.height - 50.0};
  std::string s = header(o);
  s += "<g stroke=\"#e4e4e4\" stroke-width=\"1\">\n";
  for (double t : yt) s += "<line x1=\"" + num(F.px0) + "\" x2=\"" + num(F.px1) + "\" y1=\"" + num(F.Y(t)) + "\" y2=\"" + num(F.Y(t)) + "\"/>\n";
  for (double t : xt) s += "<line y1=\"" + num(F.py0) + "\" y2=\"" + num(F.py1) + "\" x1=\"" + num(F.X(t)) + "\" x2=\"" + num(F.X(t)) + "\"/>\n";
  s += "</g>\n<rect x=\"" + num(F.px0) + "\" y=\"" + num(F.py0) + "\" width=\"" + num(F.px1 - F.px0) + "\" height=\"" + num(F.py1 - F.py0) +
      "\" fill=\"none\" stroke=\"#444\"/>\n<g fill=\"#333\">\n";
  for (double t : yt) s += "<text x=\"" + num(F.px0 - 6) + "\" y=\"" + num(F.Y(t) + 4) + "\" text-anchor=\"end\">" + tick_label(t) + "</text>\n";
  for (double t : xt) s += "<text x=\"" + num(F.X(t)) + "\" y=\"" + num(F.py1 + 16) + "\" text-anchor=\"middle\">" + tick_label(t) + "</text>\n";
  if (!o.x_label.empty())
    s += "<text x=\"" + num((F.px0 + F.px1) / 2) + "\" y=\"" + num(o.height - 12.0) + "\" text-anchor=\"middle\">" + esc(o.x_label) + "</text>\n";
  if (!o.y_label.empty())
    s += "<text transform=\"translate(16," + num((F.py0 + F.py1) / 2) + ") rotate(-90)\" text-anchor=\"middle\">" + esc(o.y_label) + "</text>\n";
  s += "</g>\n";
  const auto& pal = o.colors.empty() ? kPalette : o.colors;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Series& sr = series[k];
    const std::string color = !sr.color.empty() ? sr.color : pal[k % pal.size()];
    const std::size_t n = std::min(sr.x.size(), sr.y.size());
    s += "<g><title>" + esc(sr.label) + "</title>\n";
    if (o.style == CurveStyle::Points) {
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(sr.x[i]) && std::isfinite(sr.y[i]))
          s += "<circle cx=\"" + num(F.X(sr.x[i])) + "\" cy=\"" + num(F.Y(sr.y[i])) + "\" r=\"2.2\" fill=\"" + color + "\" fill-opacity=\"0.7\"/>\n";
    } else if (n > 0) {
      std::string d = "M" + num(F.X(sr.x[0])) + "," + num(F.Y(sr.y[0]));
      for (std::size_t i = 1; i < n; ++i) {
        const double X = F.X(sr.x[i]), Y = F.Y(sr.y[i]);
        if (o.style == CurveStyle::Steps) {
          d += " H" + num(X) + " V" + num(Y);
        } else if (o.style == CurveStyle::Smoothed) {
          // Catmull-Rom through the points, as cubic Bezier segments.
          const std::size_t a = i >= 2 ? i - 2 : 0, b = i - 1, c = i, e = std::min(n - 1, i + 1);
          const double bx = F.X(sr.x[b]), by = F.Y(sr.y[b]);
          const double c1x = bx + (X - F.X(sr.x[a])) / 6, c1y = by + (Y - F.Y(sr.y[a])) / 6;
          const double c2x = X - (F.X(sr.x[e]) - bx) / 6, c2y = Y - (F.Y(sr.y[e]) - by) / 6;
          d += " C" + num(c1x) + "," + num(c1y) + " " + num(c2x) + "," + num(c2y) + " " + num(X) + "," + num(Y);
          (void)c;
        } else {
          d += " L" + num(X) + "," + num(Y);
        }
      }
      s += "<path d=\"" + d + "\" fill=\"none\" stroke=\"" + color + "\" stroke-width=\"1.6\" stroke-linejoin=\"round\"/>\n";
    }
    s += "</g>\n";
    if (series.size() > 1) {
      const double ly = F.py0 + 8 + 18.0 * static_cast<double>(k);
      s += "<rect x=\"" + num(F.px1 + 14) + "\" y=\"" + num(ly - 8) + "\" width=\"14\" height=\"10\" fill=\"" + color + "\"/>\n<text x=\"" + num(F.px1 + 34) +
          "\" y=\"" + num(ly + 1) + "\">" + esc(sr.label) + "</text>\n";
    }
  }
  if (std::isfinite(o.marker_y)) {
    s += "<line x1=\"" + num(F.px0) + "\" x2=\"" + num(F.px1) + "\" y1=\"" + num(F.Y(o.marker_y)) + "\" y2=\"" + num(F.Y(o.marker_y)) +
        "\" stroke=\"#b00\" stroke-dasharray=\"6 4\"/>\n";
    if (!o.marker_label.empty())
      s += "<text x=\"" + num(F.px1 - 4) + "\" y=\"" + num(F.Y(o.marker_y) - 5) + "\" text-anchor=\"end\" fill=\"#b00\">" + esc(o.marker_label) + "</text>\n";
  }
  return s + "</svg>\n";
}

std::string heat_map_svg(const HeatMap& m, const ChartOptions& o) {
  const std::size_t R = m.rows.size(), C = m.cols.size();
  std::size_t label = 0;
  for (const auto& r : m.rows) label = std::max(label, r.size());
  for (const auto& c : m.cols) label = std::max(label, c.size());
  // Labels need cells of 9 px or more; without them the matrix takes the whole chart.
  const auto fit = [&](double lw) {
    const double top = (o.title.empty() ? 10.0 : 40.0) + lw, left = lw + 10;
    return std::max(3.0,
                    std::min((o.width - left - 90) / static_cast<double>(std::max<std::size_t>(C, 1)),
                             (o.height - top - 20) / static_cast<double>(std::max<std::size_t>(R, 1))));
  };
  double lw = std::min(260.0, 7.0 * static_cast<double>(label) + 10);
  if (fit(lw) < 9) lw = 0;
  const double top = (o.title.empty() ? 10.0 : 40.0) + lw, left = lw + 10, cell = fit(lw);
  double vmax = 0;
  for (double v : m.values) vmax = std::max(vmax, v);
  const auto level = [&](double v) { return vmax <= 0 ? 0.0 : o.log_color ? std::log1p(std::max(0.0, v)) / std::log1p(vmax) : v / vmax; };
  // Light yellow to dark blue (viridis-like, 5 stops).
  const auto color = [&](double t) {
    static const double stops[5][3] = {{253, 231, 37}, {94, 201, 98}, {33, 145, 140}, {59, 82, 139}, {68, 1, 84}};
    t = std::clamp(t, 0.0, 1.0) * 4;
    const int i = std::min(3, static_cast<int>(t));
    const double f = t - i;
    char b[16];
    std::snprintf(b, sizeof b, "#%02x%02x%02x", static_cast<int>(stops[i][0] + f * (stops[i + 1][0] - stops[i][0])),
                  static_cast<int>(stops[i][1] + f * (stops[i + 1][1] - stops[i][1])), static_cast<int>(stops[i][2] + f * (stops[i + 1][2] - stops[i][2])));
    return std::string(b);
  };
  ChartOptions oo = o;
  oo.width = std::max(o.width, static_cast<int>(left + cell * static_cast<double>(C) + 100));
  oo.height = std::max(o.height, static_cast<int>(top + cell * static_cast<double>(R) + 20));
  std::string s = header(oo);
  const bool labels = lw > 0;
  for (std::size_t r = 0; r < R; ++r) {
    if (labels)
      s += "<text x=\"" + num(left - 4) + "\" y=\"" + num(top + cell * (static_cast<double>(r) + 0.5) + 4) + "\" text-anchor=\"end\" font-size=\"" +
          num(std::min(12.0, cell * 0.8)) + "\">" + esc(m.rows[r]) + "</text>\n";
    for (std::size_t c = 0; c < C; ++c) {
      const double v = m.values[r * C + c];
      s += "<rect x=\"" + num(left + cell * static_cast<double>(c)) + "\" y=\"" + num(top + cell * static_cast<double>(r)) + "\" width=\"" + num(cell) +
          "\" height=\"" + num(cell) + "\" fill=\"" + (v > 0 ? color(level(v)) : std::string("#f4f4f4")) + "\"><title>" + esc(m.rows[r]) + " -> " +
          esc(m.cols[c]) + ": " + tick_label(v) + "</title></rect>\n";
    }
  }
  if (labels)
    for (std::size_t c = 0; c < C; ++c)
      s += "<text transform=\"translate(" + num(left + cell * (static_cast<double>(c) + 0.5) + 4) + "," + num(top - 4) + ") rotate(-90)\" font-size=\"" +
          num(std::min(12.0, cell * 0.8)) + "\">" + esc(m.cols[c]) + "</text>\n";
  // Colour scale.
  const double sx = left + cell * static_cast<double>(C) + 20, sy = top, sh = std::min(200.0, cell * static_cast<double>(R));
  for (int i = 0; i < 20; ++i)
    s += "<rect x=\"" + num(sx) + "\" y=\"" + num(sy + sh * (19 - i) / 20.0) + "\" width=\"14\" height=\"" + num(sh / 20 + 0.5) + "\" fill=\"" +
        color((i + 0.5) / 20.0) + "\"/>\n";
  s += "<text x=\"" + num(sx + 18) + "\" y=\"" + num(sy + 10) + "\">" + tick_label(vmax) + "</text>\n<text x=\"" + num(sx + 18) + "\" y=\"" + num(sy + sh) +
      "\">" + (o.log_color ? "1" : "0") + "</text>\n";
  return s + "</svg>\n";
}

}  // namespace segue
