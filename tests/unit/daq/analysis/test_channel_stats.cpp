// ChannelStats against independent references: long-double two-pass statistics of the
// same samples, and closed forms for lines and sines.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "daq/analysis/channel_stats.hpp"

using namespace pdrig::daq;

namespace {

struct Reference {
  long double mean = 0, rms_constant = 0, rms_linear = 0, peak_constant = 0, peak_linear = 0,
              slope = 0;
};

// Two passes in long double over x: mean, centred sums, least-squares line.
Reference reference(const std::vector<float>& x) {
  const long double n = x.size();
  long double s = 0;
  for (float v : x) s += v;
  Reference r;
  r.mean = s / n;
  const long double tc = (n - 1) / 2;
  long double m2 = 0, cxt = 0, tt = 0;
  for (std::size_t j = 0; j < x.size(); ++j) {
    const long double d = x[j] - r.mean, t = j - tc;
    m2 += d * d;
    cxt += d * t;
    tt += t * t;
  }
  r.slope = cxt / tt;
  r.rms_constant = std::sqrt(m2 / n);
  long double ss = 0;
  for (std::size_t j = 0; j < x.size(); ++j) {
    const long double e = x[j] - (r.mean + r.slope * (j - tc));
    ss += e * e;
    r.peak_linear = std::max(r.peak_linear, std::fabs(e));
    r.peak_constant = std::max(r.peak_constant, std::fabs(x[j] - r.mean));
  }
  r.rms_linear = std::sqrt(ss / n);
  return r;
}

}  // namespace

TEST(ChannelStats, matches_long_double_two_pass_reference_on_offset_noise) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd;
  std::vector<float> x(300000);
  for (std::size_t j = 0; j < x.size(); ++j)
    x[j] = static_cast<float>(0.9 + 1e-3 * nd(rng) + 1e-9 * j);
  const Reference r = reference(x);
  for (Detrend d : {Detrend::constant, Detrend::linear}) {
    ChannelStats st(1, d, 1000.0);
    for (std::size_t f = 0; f < x.size(); f += 777)
      st.push(std::span<const float>(x).subspan(f, std::min<std::size_t>(777, x.size() - f)));
    EXPECT_NEAR(st.mean(0), static_cast<double>(r.mean), 1e-15);
    if (d == Detrend::constant) {
      EXPECT_NEAR(st.rms(0), static_cast<double>(r.rms_constant), 1e-12 * r.rms_constant);
      EXPECT_NEAR(st.peak(0), static_cast<double>(r.peak_constant), 1e-15);
    } else {
      EXPECT_NEAR(st.rms(0), static_cast<double>(r.rms_linear), 1e-11 * r.rms_linear);
      EXPECT_NEAR(st.slope_per_s(0), static_cast<double>(r.slope) * 1000.0, 1e-13);
      EXPECT_TRUE(st.needs_second_pass());
      EXPECT_THROW(st.peak(0), std::logic_error);
      EXPECT_TRUE(std::isnan(st.axis(0).peak));
      st.push_second_pass(std::span<const float>(x).first(1000));
      EXPECT_THROW(st.crest_factor(0), std::logic_error);
      st.push_second_pass(std::span<const float>(x).subspan(1000));
      EXPECT_FALSE(st.needs_second_pass());
      EXPECT_NEAR(st.peak(0), static_cast<double>(r.peak_linear), 1e-13);
      EXPECT_NEAR(st.crest_factor(0), static_cast<double>(r.peak_linear / r.rms_linear), 1e-9);
      EXPECT_THROW(st.push(x), std::logic_error);
    }
  }
}

TEST(ChannelStats, keeps_digits_on_a_large_offset_over_1e8_samples) {
  // 0.9 V offset with +-1e-4 V steps over 1e8 samples: a naive sum of squares loses all
  // digits (0.81 against 1e-8); the block-merged moments must keep ~1e-6 relative.
  // Samples cycle through three float levels 0.9 - 1e-4, 0.9, 0.9 + 1e-4 (period 3),
  // so the exact mean and variance follow from the level values and their counts.
  const std::uint64_t n = 100'000'000;
  const float levels[3] = {0.9f - 1e-4f, 0.9f, 0.9f + 1e-4f};
  ChannelStats st(1, Detrend::constant, 25600.0);
  std::vector<float> block(1 << 16);
  std::uint64_t j = 0;
  while (j < n) {
    const std::size_t m = static_cast<std::size_t>(std::min<std::uint64_t>(block.size(), n - j));
    for (std::size_t i = 0; i < m; ++i) block[i] = levels[(j + i) % 3];
    st.push(std::span<const float>(block).first(m));
    j += m;
  }
  // n = 1e8 = 3 * 33333333 + 1: one extra sample of level 0.
  long double sum = 0, sq = 0;
  for (int i = 0; i < 3; ++i) sum += 33333333.0L * levels[i];
  sum += levels[0];
  const long double mean = sum / n;
  for (int i = 0; i < 3; ++i) sq += 33333333.0L * (levels[i] - mean) * (levels[i] - mean);
  sq += (levels[0] - mean) * (levels[0] - mean);
  const double rms = static_cast<double>(std::sqrt(sq / n));
  EXPECT_NEAR(st.mean(0), static_cast<double>(mean), 1e-15);
  EXPECT_NEAR(st.rms(0), rms, 1e-9 * rms);
  EXPECT_NEAR(st.peak(0), static_cast<double>(levels[2] - mean), 1e-12);
}

TEST(ChannelStats, sine_rms_is_amplitude_over_root_two) {
  // A sin(2 pi f t) over whole periods: rms = A / sqrt 2, peak = A, crest = sqrt 2.
  const double fs = 10000, f = 50, a = 2.5;
  std::vector<float> x(10000);  // 50 periods
  for (std::size_t j = 0; j < x.size(); ++j)
    x[j] = static_cast<float>(a * std::sin(2 * std::numbers::pi * f * j / fs));
  ChannelStats st(1, Detrend::none, fs);
  st.push(x);
  EXPECT_NEAR(st.rms(0), a / std::sqrt(2.0), 1e-7 * a);
  EXPECT_NEAR(st.peak(0), a, 1e-6 * a);
  EXPECT_NEAR(st.crest_factor(0), std::sqrt(2.0), 1e-6);
}

TEST(ChannelStats, detrend_none_keeps_the_offset_in_rms) {
  std::vector<float> x{1, -1, 1, -1};
  ChannelStats none(1, Detrend::none, 1.0);
  none.push(x);
  ChannelStats c(1, Detrend::constant, 1.0);
  std::vector<float> y{3, 1, 3, 1};
  c.push(y);
  none.push(std::vector<float>{});
  EXPECT_DOUBLE_EQ(none.rms(0), 1.0);
  EXPECT_DOUBLE_EQ(c.rms(0), 1.0);
  EXPECT_DOUBLE_EQ(c.mean(0), 2.0);
  EXPECT_DOUBLE_EQ(c.peak(0), 1.0);
  ChannelStats none2(1, Detrend::none, 1.0);
  none2.push(y);
  EXPECT_DOUBLE_EQ(none2.rms(0), std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(none2.peak(0), 3.0);
}

TEST(ChannelStats, linear_detrend_of_a_pure_line_leaves_nothing) {
  std::vector<float> x(5000);
  for (std::size_t j = 0; j < x.size(); ++j) x[j] = 2.0f + 0.5f * static_cast<float>(j);
  ChannelStats st(1, Detrend::linear, 100.0);
  st.push(x);
  EXPECT_NEAR(st.rms(0), 0.0, 1e-9);
  EXPECT_NEAR(st.slope_per_s(0), 50.0, 1e-9);  // 0.5 per sample at 100 Hz
  st.push_second_pass(x);
  EXPECT_NEAR(st.peak(0), 0.0, 1e-9);
}

TEST(ChannelStats, vector_rms_is_root_sum_of_squares_over_axes) {
  // Three axes, interleaved: constant-detrended rms 3, 4, 12 -> vector 13.
  std::vector<float> x;
  for (int j = 0; j < 100; ++j) {
    const float s = j % 2 == 0 ? 1.0f : -1.0f;
    x.insert(x.end(), {3 * s + 7, 4 * s, 12 * s - 1});
  }
  ChannelStats st(3, Detrend::constant, 1.0);
  st.push(x);
  EXPECT_NEAR(st.rms(0), 3, 1e-12);
  EXPECT_NEAR(st.rms(1), 4, 1e-12);
  EXPECT_NEAR(st.rms(2), 12, 1e-12);
  EXPECT_NEAR(st.vector_rms(), 13, 1e-12);
  const double r[] = {3, 4, 12};
  EXPECT_DOUBLE_EQ(vector_rms(r), 13);
}

TEST(ChannelStats, rejects_bad_construction_and_partial_frames_and_no_data) {
  EXPECT_THROW(ChannelStats(0, Detrend::none, 1.0), std::invalid_argument);
  EXPECT_THROW(ChannelStats(1, Detrend::none, 0.0), std::invalid_argument);
  ChannelStats st(2, Detrend::none, 1.0);
  EXPECT_THROW(st.rms(0), std::logic_error);
  std::vector<float> odd(3);
  EXPECT_THROW(st.push(odd), std::invalid_argument);
}

TEST(ChannelStats, second_pass_longer_than_first_is_rejected) {
  std::vector<float> x(100, 1.0f);
  ChannelStats st(1, Detrend::linear, 1.0);
  st.push(x);
  std::vector<float> y(101, 1.0f);
  EXPECT_THROW(st.push_second_pass(y), std::invalid_argument);
}

// A zero signal (an axis the sensor does not have, all zeros) has no crest factor: peak /
// rms is 0 / 0, reported as NaN (null in JSON, "-" in the text table), not infinity.
TEST(ChannelStats, zero_signal_has_no_crest_factor) {
  ChannelStats st(1, Detrend::none, 1000.0);
  std::vector<float> zeros(256, 0.0f);
  st.push(zeros);
  EXPECT_EQ(st.rms(0), 0.0);
  EXPECT_TRUE(std::isnan(st.crest_factor(0)));
}
