// find_peaks: local maxima, ranking, separation, limits, and log-parabolic refinement,
// which is exact for a Gaussian line (its log is a parabola).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "daq/analysis/peaks.hpp"

using namespace pdrig::daq;

namespace {

struct Line {
  double centre_hz, height, sigma_hz;
};

void gaussians(const std::vector<Line>& lines, std::vector<double>& f, std::vector<double>& v) {
  f.clear();
  v.clear();
  for (int k = 0; k <= 1000; ++k) {
    const double fk = 0.5 * k;  // 0.5 Hz bins
    double s = 1e-9;            // floor, keeps log finite
    for (const Line& l : lines)
      s += l.height * std::exp(-0.5 * std::pow((fk - l.centre_hz) / l.sigma_hz, 2));
    f.push_back(fk);
    v.push_back(s);
  }
}

}  // namespace

TEST(Peaks, log_parabola_recovers_a_gaussian_line_exactly) {
  std::vector<double> f, v;
  gaussians({{100.13, 5.0, 0.8}}, f, v);
  const auto p = find_peaks(f, v, 1, 0);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].bin, 200u);
  EXPECT_NEAR(p[0].frequency_hz, 100.13, 1e-8);
  EXPECT_NEAR(p[0].value, 5.0, 1e-8);
  EXPECT_EQ(p[0].bin_frequency_hz, 100.0);
  EXPECT_EQ(p[0].bin_value, v[200]);
}

TEST(Peaks, ranked_strongest_first_and_limited_in_count) {
  std::vector<double> f, v;
  gaussians({{50, 1.0, 1}, {150, 3.0, 1}, {300.2, 2.0, 1}}, f, v);
  const auto p = find_peaks(f, v, 2, 0);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p[0].frequency_hz, 150, 1e-6);
  EXPECT_NEAR(p[1].frequency_hz, 300.2, 1e-6);
}

TEST(Peaks, weaker_peak_within_min_separation_is_dropped) {
  std::vector<double> f, v;
  gaussians({{100, 3.0, 0.6}, {104, 1.0, 0.6}, {200, 0.5, 0.6}}, f, v);
  const auto close = find_peaks(f, v, 5, 5.0);
  ASSERT_EQ(close.size(), 2u);
  EXPECT_NEAR(close[0].frequency_hz, 100, 1e-6);
  EXPECT_NEAR(close[1].frequency_hz, 200, 1e-6);
  EXPECT_EQ(find_peaks(f, v, 5, 3.0).size(), 3u);
}

TEST(Peaks, frequency_and_value_limits_apply) {
  std::vector<double> f, v;
  gaussians({{50, 1.0, 1}, {150, 3.0, 1}, {300, 2.0, 1}}, f, v);
  PeakLimits lim;
  lim.lo_hz = 100;
  lim.hi_hz = 400;
  lim.min_value = 2.5;
  const auto p = find_peaks(f, v, 5, 0, lim);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NEAR(p[0].frequency_hz, 150, 1e-6);
}

TEST(Peaks, end_bins_are_never_peaks_and_plateaus_report_their_middle) {
  const std::vector<double> f{0, 1, 2, 3, 4, 5, 6, 7};
  const std::vector<double> v{9, 1, 2, 2, 2, 1, 3, 8};
  const auto p = find_peaks(f, v, 10, 0);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].bin, 3u);
  EXPECT_EQ(p[0].frequency_hz, 3.0);  // plateau: not interpolated
  // A plateau that rises again is not a maximum.
  const std::vector<double> w{0, 1, 1, 2, 0};
  const auto q = find_peaks(std::vector<double>{0, 1, 2, 3, 4}, w, 10, 0);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].bin, 3u);
}

TEST(Peaks, zero_neighbour_disables_interpolation) {
  const std::vector<double> f{0, 1, 2, 3};
  const std::vector<double> v{0, 0, 4, 1};
  const auto p = find_peaks(f, v, 1, 0);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].frequency_hz, 2.0);
  EXPECT_EQ(p[0].value, 4.0);
}

TEST(Peaks, rejects_mismatched_or_unsorted_axes) {
  EXPECT_THROW(find_peaks(std::vector<double>{0, 1}, std::vector<double>{1, 2, 3}, 1, 0),
               std::invalid_argument);
  EXPECT_THROW(find_peaks(std::vector<double>{0, 2, 1}, std::vector<double>{1, 2, 3}, 1, 0),
               std::invalid_argument);
  EXPECT_THROW(find_peaks(std::vector<double>{0, 1, 2}, std::vector<double>{1, 2, 3}, 1, -1),
               std::invalid_argument);
}
