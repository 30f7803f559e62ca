#include <gtest/gtest.h>

#include <cmath>

#include "sim/gear/gear_geometry.hpp"

using namespace pdrig::sim::gear;

namespace {
GearPairGeometry standard(int z1, int z2) {
  GearPairGeometry g;
  g.module_m = 3e-3;
  g.driver_teeth = z1;
  g.driven_teeth = z2;
  g.pressure_angle_rad = 20 * M_PI / 180;
  g.face_width_m = 0.02;
  return g;
}
}  // namespace

TEST(GearGeometry, radii_follow_the_module) {
  GearPairGeometry g = standard(30, 90);
  EXPECT_DOUBLE_EQ(g.pitch_radius_m(1), 0.045);
  EXPECT_DOUBLE_EQ(g.pitch_radius_m(2), 0.135);
  EXPECT_NEAR(g.base_radius_m(1), 0.045 * std::cos(20 * M_PI / 180), 1e-15);
  EXPECT_DOUBLE_EQ(g.tip_radius_m(1), 0.048);
  EXPECT_DOUBLE_EQ(g.center_distance_m(), 0.18);
  EXPECT_NEAR(g.working_pressure_angle_rad(), 20 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(g.mesh_frequency_hz(300), 150.0);
  EXPECT_DOUBLE_EQ(g.ratio(), 3.0);
}

// Handbook value: two standard 20 deg, 20-tooth gears have a transverse contact ratio
// of 1.557 (e.g. Maitra, Handbook of Gear Design, table of eps_alpha); 1e-3 is the
// table's rounding.
TEST(GearGeometry, contact_ratio_matches_handbook_value) {
  EXPECT_NEAR(standard(20, 20).contact_ratio(), 1.557, 1e-3);
  // More teeth, longer path of contact.
  EXPECT_GT(standard(30, 90).contact_ratio(), standard(20, 20).contact_ratio());
}

TEST(GearGeometry, invalid_pair_is_rejected) {
  GearPairGeometry g = standard(30, 90);
  g.addendum_coefficient = 0.2;  // teeth too short to keep one pair in contact
  EXPECT_THROW(g.validate(), std::invalid_argument);
  g = standard(30, 90);
  g.module_m = 0;
  EXPECT_THROW(g.validate(), std::invalid_argument);
}
