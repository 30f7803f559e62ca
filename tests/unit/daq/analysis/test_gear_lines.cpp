// Gear-pair line frequencies, labels and order axis.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "daq/analysis/gear_lines.hpp"

using namespace pdrig::daq;

TEST(GearLines, shaft_and_mesh_frequencies_follow_from_speed_and_teeth) {
  // 300 rpm driver, 20 : 60 teeth (ratio 3, as the paper's rig): f1 = 5 Hz,
  // f2 = 5/3 Hz, GMF = 100 Hz.
  const GearFrequencies g = gear_frequencies(300, 20, 60);
  EXPECT_DOUBLE_EQ(g.driver_shaft_hz, 5.0);
  EXPECT_DOUBLE_EQ(g.driven_shaft_hz, 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(g.mesh_hz, 100.0);
  EXPECT_NEAR(g.driven_shaft_hz * 60, g.mesh_hz, 1e-12);  // z2 f2 = z1 f1
}

TEST(GearLines, lines_carry_readable_labels_in_priority_order) {
  const auto lines = gear_lines(gear_frequencies(300, 20, 60), 3, 2, 2);
  // 3 GMF + 2 + 2 shaft harmonics + 3 * 2 shafts * 2 orders * 2 sides.
  ASSERT_EQ(lines.size(), 3u + 4u + 24u);
  EXPECT_EQ(lines[0].label, "1x GMF");
  EXPECT_EQ(lines[2].label, "3x GMF");
  EXPECT_DOUBLE_EQ(lines[2].frequency_hz, 300.0);
  EXPECT_EQ(lines[3].label, "1x f1");
  EXPECT_EQ(lines[6].label, "2x f2");
  EXPECT_EQ(lines[7].label, "1x GMF - 1x f1");
  EXPECT_DOUBLE_EQ(lines[7].frequency_hz, 95.0);
  EXPECT_EQ(lines[7].shaft_order, -1);
  EXPECT_EQ(lines[8].label, "1x GMF + 1x f1");
  EXPECT_EQ(lines[9].label, "1x GMF - 2x f1");
  EXPECT_EQ(lines[11].label, "1x GMF - 1x f2");
  EXPECT_EQ(lines[12].label, "1x GMF + 1x f2");
  EXPECT_EQ(lines[12].kind, LineKind::driven_sideband);
  EXPECT_EQ(lines.back().label, "3x GMF + 2x f2");
}

TEST(GearLines, sidebands_at_or_below_zero_are_dropped) {
  // GMF = 2 f1 (2 teeth): 1x GMF - 2x f1 = 0 Hz and - 3x f1 < 0 are not lines.
  const auto lines = gear_lines(gear_frequencies(60, 2, 2), 1, 3, 0);
  for (const auto& l : lines) EXPECT_GT(l.frequency_hz, 0) << l.label;
  EXPECT_EQ(lines.size(), 1u + 4u + 4u);  // GMF, f1: -1, +1..+3, f2 likewise
}

TEST(GearLines, peaks_get_the_nearest_line_within_tolerance) {
  const auto lines = gear_lines(gear_frequencies(300, 20, 60), 3, 2, 1);
  Peak a;
  a.frequency_hz = 200.3;  // 2x GMF
  Peak b;
  b.frequency_hz = 105.1;  // 1x GMF + 1x f1 (105); 1x GMF + 3x f2 would be 105 too: not generated
  Peak c;
  c.frequency_hz = 250.0;  // nothing near
  const Peak peaks[] = {a, b, c};
  const auto out = label_peaks(peaks, lines, 0.5);
  ASSERT_EQ(out.size(), 3u);
  ASSERT_TRUE(out[0].line);
  EXPECT_EQ(out[0].line->label, "2x GMF");
  EXPECT_NEAR(out[0].error_hz, 0.3, 1e-12);
  ASSERT_TRUE(out[1].line);
  EXPECT_EQ(out[1].line->label, "1x GMF + 1x f1");
  EXPECT_FALSE(out[2].line);
  EXPECT_EQ(out[2].error_hz, 0.0);
}

TEST(GearLines, equal_distance_prefers_the_earlier_line) {
  // Equal teeth: f1 = f2, so "1x GMF - 1x f1" and "1x GMF - 1x f2" coincide;
  // the f1 sideband comes first.
  const auto lines = gear_lines(gear_frequencies(600, 30, 30), 1, 1, 0);
  Peak p;
  p.frequency_hz = 290.0;
  const Peak peaks[] = {p};
  EXPECT_EQ(label_peaks(peaks, lines, 1.0)[0].line->label, "1x GMF - 1x f1");
}

TEST(GearLines, order_axis_divides_by_shaft_frequency) {
  const std::vector<double> f{0, 12.5, 25, 50};
  const auto o = order_axis(f, 25.0);
  EXPECT_EQ(o, (std::vector<double>{0, 0.5, 1, 2}));
  EXPECT_THROW(order_axis(f, 0), std::invalid_argument);
}

TEST(GearLines, rejects_bad_speed_teeth_and_counts) {
  try {
    gear_frequencies(-5, 20, 60);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("speed_rpm = -5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gear_frequencies(300, 0, 60), std::invalid_argument);
  EXPECT_THROW(gear_lines(gear_frequencies(300, 20, 60), -1, 0, 0), std::invalid_argument);
  RigInfo rig;
  rig.driver_teeth = 20;
  try {
    gear_frequencies(rig, 300);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rig.driven_teeth = 0"), std::string::npos) << e.what();
  }
  rig.driven_teeth = 60;
  EXPECT_DOUBLE_EQ(gear_frequencies(rig, 300).mesh_hz, 100.0);
}
