#include <gtest/gtest.h>

#include <cmath>

#include "daq/study_table.hpp"

using namespace pdrig::daq;

TEST(StudyTable, tabulates_by_fill_and_speed_and_finds_the_best_fill) {
  std::vector<StudyPoint> p = {
      {300, 0.0, 2.0}, {300, 0.88, 1.0}, {300, 0.9, 1.2},
      {600, 0.0, 4.0}, {600, 0.88, 3.0}, {600, 0.9, 2.5},
  };
  StudyTable t = make_study_table(p, "vector_rms", "m/s^2");
  ASSERT_EQ(t.speeds_rpm, (std::vector<double>{300, 600}));
  ASSERT_EQ(t.filling_rates, (std::vector<double>{0.0, 0.88, 0.9}));
  EXPECT_DOUBLE_EQ(*t.cells[2][0], 1.2);
  ASSERT_EQ(t.best.size(), 2u);
  EXPECT_DOUBLE_EQ(t.best[0].filling_rate, 0.88);
  // Halving the RMS is 20 log10(2) = 6.0206 dB and 50 %.
  EXPECT_NEAR(*t.best[0].reduction_db, 6.020599913, 1e-9);
  EXPECT_NEAR(*t.best[0].reduction_percent, 50.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.best[1].filling_rate, 0.9);
  EXPECT_NEAR(*t.best[1].reduction_db, 20 * std::log10(4.0 / 2.5), 1e-12);
}

TEST(StudyTable, repeated_points_average_as_rms_and_missing_cells_stay_empty) {
  // sqrt((3^2 + 4^2) / 2) = sqrt(12.5)
  std::vector<StudyPoint> p = {{1000, 0.6, 3.0}, {1000.2, 0.6, 4.0}, {300, 0.0, 1.0}};
  StudyTable t = make_study_table(p, "vector_rms", "m/s^2");
  ASSERT_EQ(t.speeds_rpm.size(), 2u);
  EXPECT_NEAR(*t.cells[1][1], std::sqrt(12.5), 1e-12);
  EXPECT_EQ(t.runs[1][1], 2);
  EXPECT_FALSE(t.cells[1][0].has_value());
  ASSERT_EQ(t.best.size(), 1u);  // 300 rpm has no run with particles
  EXPECT_FALSE(t.best[0].baseline.has_value());
  EXPECT_FALSE(t.best[0].reduction_db.has_value());
}

TEST(StudyTable, unknown_speed_and_fill_get_their_own_column_and_row) {
  std::vector<StudyPoint> p = {{NAN, NAN, 1.0}, {1800, NAN, 2.0}};
  StudyTable t = make_study_table(p, "vector_rms", "V");
  ASSERT_EQ(t.speeds_rpm.size(), 2u);
  EXPECT_DOUBLE_EQ(t.speeds_rpm[0], 1800);
  EXPECT_TRUE(std::isnan(t.speeds_rpm[1]));
  ASSERT_EQ(t.filling_rates.size(), 1u);
  EXPECT_TRUE(t.best.empty());
}
