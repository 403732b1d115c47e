// plot/svg_chart.h: well-formed SVG with every series, escaped labels, nice ticks, heat maps.
#include <gtest/gtest.h>

#include <string>

#include "segue/plot/svg_chart.h"

using namespace segue;

namespace {
int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}
}  // namespace

TEST(SvgChart, CurveStyleNames) {
  CurveStyle s{};
  EXPECT_TRUE(curve_style_from_name("steps", s));
  EXPECT_EQ(s, CurveStyle::Steps);
  EXPECT_TRUE(curve_style_from_name("smoothed", s));
  EXPECT_EQ(s, CurveStyle::Smoothed);
  EXPECT_FALSE(curve_style_from_name("bars", s));
}

TEST(SvgChart, LineChartHoldsEverySeriesAndEscapesText) {
  Series a{"walk <left>", {0, 1, 2, 3}, {0, 2, 1, 3}, ""}, b{"run & jump", {0, 1, 2, 3}, {3, 1, 2, 0}, "#ff0000"};
  ChartOptions o;
  o.title = "Transitions \"per\" frame";
  o.marker_y = 1.5;
  o.marker_label = "threshold";
  const std::string svg = line_chart_svg({a, b}, o);
  EXPECT_EQ(svg.rfind("<svg", 0) == 0 || svg.rfind("<?xml", 0) == 0, true);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("walk &lt;left&gt;"), std::string::npos);
  EXPECT_NE(svg.find("run &amp; jump"), std::string::npos);
  EXPECT_NE(svg.find("&quot;per&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("walk <left>"), std::string::npos);
  EXPECT_NE(svg.find("#ff0000"), std::string::npos);
  EXPECT_NE(svg.find("threshold"), std::string::npos);
  EXPECT_GE(count(svg, "<path") + count(svg, "<polyline"), 2);
}

TEST(SvgChart, HeatMapHasACellPerValueAndItsLabels) {
  HeatMap m{{"walk", "run"}, {"walk", "run", "idle"}, {5, 0, 1, 2, 9, 0}};
  const std::string svg = heat_map_svg(m, {});
  EXPECT_NE(svg.find("idle"), std::string::npos);
  EXPECT_GE(count(svg, "<rect"), 6);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}
