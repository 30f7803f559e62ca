#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "daq/emulator/damper_model.hpp"

using pdrig::daq::DamperModel;
using pdrig::daq::damper_attenuation;
using pdrig::daq::damper_filling_shape;
using pdrig::daq::damper_speed_depth;

namespace {

const std::vector<double> sweep = {0, 0.6, 0.7, 0.8, 0.85, 0.87, 0.88, 0.89, 0.9, 0.91, 0.92, 0.95};
const std::vector<double> coarse = {0.6, 0.7, 0.8, 0.85, 0.9, 0.95};
const std::vector<double> speeds = {300, 600, 1000};

double argmin_on(const std::vector<double>& grid, double speed) {
  return *std::min_element(grid.begin(), grid.end(), [&](double a, double b) {
    return damper_attenuation(speed, a) < damper_attenuation(speed, b);
  });
}

}  // namespace

TEST(DamperModel, attenuation_is_exactly_one_without_particles) {
  for (double speed : {0.0, 1.0, 300.0, 600.0, 1000.0, 5000.0})
    EXPECT_EQ(damper_attenuation(speed, 0.0), 1.0) << speed;
}

TEST(DamperModel, filling_shape_is_one_at_the_optimum_and_never_above) {
  const DamperModel m;
  EXPECT_EQ(damper_filling_shape(m, 0.88), 1.0);
  for (int i = 0; i <= 1000; ++i) {
    const double g = damper_filling_shape(m, i / 1000.0);
    EXPECT_GE(g, 0.0);
    EXPECT_LE(g, 1.0);
  }
}

TEST(DamperModel, attenuation_is_smallest_at_88_percent_on_the_sweep_grid_at_every_speed) {
  for (double speed : speeds) {
    EXPECT_EQ(argmin_on(sweep, speed), 0.88) << speed << " rpm";
    // The neighbours of the optimum lose at least 10 % of the damper's effect there.
    const double best = 1 - damper_attenuation(speed, 0.88);
    EXPECT_LT(1 - damper_attenuation(speed, 0.87), 0.9 * best) << speed;
    EXPECT_LT(1 - damper_attenuation(speed, 0.89), 0.9 * best) << speed;
  }
}

TEST(DamperModel, coarse_sweep_finds_90_percent_as_in_the_paper) {
  for (double speed : speeds) EXPECT_EQ(argmin_on(coarse, speed), 0.9) << speed << " rpm";
}

TEST(DamperModel, effect_grows_from_300_to_600_rpm_and_weakens_at_1000_rpm) {
  const DamperModel m;
  const double d300 = damper_speed_depth(m, 300), d600 = damper_speed_depth(m, 600),
               d1000 = damper_speed_depth(m, 1000);
  EXPECT_NEAR(d300, 0.429, 0.001);  // the values documented in damper_model.hpp
  EXPECT_NEAR(d600, 0.618, 0.001);
  EXPECT_NEAR(d1000, 0.347, 0.001);
  EXPECT_EQ(damper_speed_depth(m, 0), 0.0);
  // Falls faster above the peak (pinning) than it rises below it.
  EXPECT_LT(damper_speed_depth(m, 650 * 1.5), damper_speed_depth(m, 650 / 1.5));
}

TEST(DamperModel, attenuation_stays_between_one_minus_peak_depth_and_one) {
  const DamperModel m;
  for (double speed = 0; speed <= 3000; speed += 25)
    for (int i = 0; i <= 100; ++i) {
      const double a = damper_attenuation(m, speed, i / 100.0);
      EXPECT_GE(a, 1 - m.peak_depth);
      EXPECT_LE(a, 1.0);
    }
}

TEST(DamperModel, rejects_filling_rate_outside_the_unit_interval) {
  EXPECT_THROW(damper_attenuation(600, 88), std::invalid_argument);
  EXPECT_THROW(damper_attenuation(600, -0.1), std::invalid_argument);
  EXPECT_THROW(damper_attenuation(-600, 0.5), std::invalid_argument);
}
