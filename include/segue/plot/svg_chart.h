#pragma once
// Charts as standalone SVG documents (any browser shows them; no GUI dependency): line charts of
// several series with lines, steps, smoothed curves or points, an optional horizontal marker
// line, and heat maps of a labelled matrix. Axes get "nice" ticks (1, 2, 5 x 10^k).
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace segue {

enum class CurveStyle { Lines, Steps, Smoothed, Points };

struct Series {
  std::string label;
  std::vector<double> x, y;  // same length
  std::string color;         // CSS colour; empty: the chart's palette
};

struct ChartOptions {
  std::string title, x_label, y_label;
  int width = 960, height = 440;  // pixels
  CurveStyle style = CurveStyle::Lines;
  std::vector<std::string> colors;                             // palette; empty: a default colour-blind-safe one
  double marker_y = std::numeric_limits<double>::quiet_NaN();  // dashed horizontal line (e.g. a threshold)
  std::string marker_label;
  bool log_color = true;  // heat maps: colour by log(1 + value)
};

std::string line_chart_svg(const std::vector<Series>& series, const ChartOptions& options);

struct HeatMap {
  std::vector<std::string> rows, cols;  // labels
  std::vector<double> values;           // rows x cols, row-major
};
std::string heat_map_svg(const HeatMap& map, const ChartOptions& options);

// "lines", "steps", "smooth" (or "smoothed"), "points"; false if unknown.
bool curve_style_from_name(const std::string& name, CurveStyle& out);

}  // namespace segue
