// The SVG chart writer: tick values, escaping, element structure per series, line
// breaks on a log axis, thinning that keeps narrow peaks, and well-formed XML checked
// by Debian's xmllint.
#include <cmath>
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "compare/svg_plot.hpp"
#include "tests/support/temp_dir.hpp"

namespace pdrig::compare::svg {
namespace {

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

/// The d attribute of the path inside the series group called `name`.
std::string path_of(const std::string& svg, const std::string& name) {
  const auto g = svg.find("<g class=\"series\" data-series=\"" + name + "\"");
  if (g == std::string::npos) return "";
  const auto d = svg.find(" d=\"", g);
  return svg.substr(d + 4, svg.find('"', d + 4) - d - 4);
}

TEST(NiceTicks, are_one_two_or_five_times_a_power_of_ten_covering_the_range) {
  EXPECT_EQ(nice_ticks(0, 1, 5), (std::vector<double>{0, 0.2, 0.4, 0.6, 0.8, 1.0}));
  EXPECT_EQ(nice_ticks(0, 3200, 6), (std::vector<double>{0, 1000, 2000, 3000, 4000}));  // 533 -> 1000
  EXPECT_EQ(nice_ticks(0, 3200, 8), (std::vector<double>{0, 500, 1000, 1500, 2000, 2500, 3000, 3500}));
  const auto t = nice_ticks(-0.3, 0.7, 5);
  ASSERT_FALSE(t.empty());
  EXPECT_LE(t.front(), -0.3);
  EXPECT_GE(t.back(), 0.7);
  EXPECT_TRUE(nice_ticks(1, 1, 5).empty());
}

TEST(EscapeXml, replaces_the_five_special_characters) {
  EXPECT_EQ(escape_xml("a<b & \"c\" > 'd'"), "a&lt;b &amp; &quot;c&quot; &gt; &#39;d&#39;");
}

Plot two_series_plot() {
  Plot p;
  p.id = "t1";
  p.title = "Spectra <test> & more";
  p.x = {"frequency", "Hz", Scale::linear, 0, 100};
  p.y = {"amplitude", "m/s^2", Scale::log};
  Series a{"measured 0 %", {}, {}, Stroke::dashed, "#1f4e9c"};
  Series b{"simulated 0 %", {}, {}, Stroke::solid, "#c0392b"};
  for (int k = 0; k <= 100; ++k) {
    a.x.push_back(k);
    a.y.push_back(k == 50 ? 1.0 : 1e-3);
    b.x.push_back(k);
    b.y.push_back(k == 20 ? 0.0 : 2e-3);  // 0 on a log axis breaks the line
  }
  p.series = {a, b};
  p.markers = {{30, "1x GMF"}, {60, "2x GMF"}, {400, "out of range"}};
  return p;
}

TEST(RenderSvg, writes_one_group_path_and_legend_entry_per_series_and_the_markers) {
  const std::string s = render(two_series_plot());
  EXPECT_EQ(count(s, "<g class=\"series\""), 2u);
  EXPECT_EQ(count(s, "<g class=\"legend-entry\""), 2u);
  EXPECT_NE(s.find("data-series=\"measured 0 %\""), std::string::npos);
  EXPECT_NE(s.find("<title>Spectra &lt;test&gt; &amp; more</title>"), std::string::npos);
  EXPECT_EQ(count(s, "class=\"marker-line\""), 2u);  // the marker at 400 Hz lies outside 0..100
  EXPECT_NE(s.find("data-label=\"2x GMF\""), std::string::npos);
  EXPECT_NE(s.find("frequency [Hz]"), std::string::npos);
  EXPECT_NE(s.find("amplitude [m/s^2]"), std::string::npos);
  // Dashed measured, solid simulated.
  const auto gm = s.find("data-series=\"measured 0 %\"");
  EXPECT_NE(s.find("stroke-dasharray", gm), std::string::npos);
  const auto gs = s.find("<g class=\"series\" data-series=\"simulated 0 %\"");
  EXPECT_EQ(s.substr(gs, s.find("</g>", gs) - gs).find("stroke-dasharray"), std::string::npos);
  // The log axis spans whole decades 1e-3 .. 1: major ticks 0.001, 0.01, 0.1, 1.
  for (const char* t : {">0.001<", ">0.01<", ">0.1<", ">1<"}) EXPECT_NE(s.find(t), std::string::npos) << t;
  // The zero breaks the simulated line into two pieces: two "M" commands.
  EXPECT_EQ(count(path_of(s, "simulated 0 %"), "M"), 2u);
  EXPECT_EQ(count(path_of(s, "measured 0 %"), "M"), 1u);
}

TEST(RenderSvg, maps_values_to_pixels_linearly_and_logarithmically) {
  Plot p;
  p.id = "map";
  p.width = 420;   // plot area x: 74 .. 200 (legend 220 px)
  p.height = 286;  // plot area y: 34 .. 234
  p.x = {"x", "", Scale::linear, 0, 10};
  p.y = {"y", "", Scale::log, 1e-2, 1e2};
  p.series = {Series{"s", {0, 5, 10}, {1e-2, 1, 1e2}}};
  const std::string d = path_of(render(p), "s");
  // x: 0 -> 74, 5 -> 137, 10 -> 200; y (log, 4 decades over 200 px): 1e-2 -> 234, 1 -> 134, 1e2 -> 34.
  EXPECT_EQ(d, "M74.0 234.0L137.0 134.0L200.0 34.0");
}

TEST(RenderSvg, thinning_keeps_a_one_bin_peak_of_a_long_series) {
  Plot p;
  p.id = "thin";
  p.x = {"f", "Hz", Scale::linear, 0, 20000};
  p.y = {"a", "", Scale::log};
  Series s;
  s.name = "long";
  for (int k = 0; k <= 20000; ++k) {
    s.x.push_back(k);
    s.y.push_back(k == 12345 ? 5.0 : 1e-3 * (1 + 0.1 * std::sin(k)));
  }
  p.series = {s};
  const std::string svg_text = render(p);
  const std::string d = path_of(svg_text, "long");
  const std::size_t points = count(d, "L") + count(d, "M");
  EXPECT_LT(points, 3000u);  // 526 px columns, at most 4 points each
  // The peak's pixel y is the top of the log axis (5 -> decade range 1e-4 .. 10).
  const double y0 = 34, y1 = 400 - 52;
  const double y_peak = y1 + (std::log10(5.0) + 4) / 5 * (y0 - y1);
  char want[32];
  std::snprintf(want, sizeof want, " %.1f", y_peak);
  EXPECT_NE(d.find(want), std::string::npos) << want;
}

TEST(RenderSvg, rejects_mismatched_series_and_empty_ranges) {
  Plot p = two_series_plot();
  p.series[0].y.pop_back();
  EXPECT_THROW(render(p), std::invalid_argument);
  p = two_series_plot();
  p.y.min = 0;  // log axis
  EXPECT_THROW(render(p), std::invalid_argument);
  p = two_series_plot();
  p.x.min = 5;
  p.x.max = 5;
  EXPECT_THROW(render(p), std::invalid_argument);
}

TEST(RenderSvg, output_is_well_formed_xml_according_to_xmllint) {
  test::TempDir dir;
  Plot p = two_series_plot();
  p.series[0].name = "a \"quoted\" <name> & more";
  p.series[1].dot = Dot::square;
  std::ofstream(dir / "p.svg") << xml_declaration << render(p);
  int rc = -1;
  test::run_command("xmllint --noout " + (dir / "p.svg").string() + " 2>&1", &rc);
  EXPECT_EQ(rc, 0);
  // And a broken file is caught, so the check can fail.
  std::ofstream(dir / "bad.svg") << "<svg><g></svg>";
  test::run_command("xmllint --noout " + (dir / "bad.svg").string() + " 2>/dev/null", &rc);
  EXPECT_NE(rc, 0);
}

}  // namespace
}  // namespace pdrig::compare::svg
