// Live RMS and PSD against closed forms: a sine of amplitude A has RMS A/sqrt(2);
// its Welch PSD peaks at the sine's frequency.
#include <gtest/gtest.h>

#include <cmath>

#include "daq/stream/live_analysis.hpp"

using namespace pdrig::daq::stream;

TEST(LiveAnalysis, sliding_rms_of_a_sine_is_amplitude_over_root_two) {
  const double fs = 6400, f = 200;  // 32 samples per period: the 1 s window holds whole periods
  LiveAnalysis la(fs, 2, 2.0, 1.0, 1024);
  std::vector<float> v;
  for (int k = 0; k < 3 * 6400; ++k) {
    v.push_back(static_cast<float>(2.0 * std::sin(2 * M_PI * f * k / fs)));
    v.push_back(k < 2 * 6400 ? 100.0f : 0.5f);  // the old level leaves the window
  }
  la.push(v);
  auto s = la.snapshot(256);
  ASSERT_EQ(s.rms.size(), 2u);
  // Tolerance: float32 rounding of the samples, ~1e-7 relative.
  EXPECT_NEAR(s.rms[0], 2.0 / std::sqrt(2.0), 1e-5);
  EXPECT_NEAR(s.rms[1], 0.0, 1e-6);  // constant detrend: a constant has zero RMS
  EXPECT_EQ(s.frames_total, 3u * 6400);
  EXPECT_EQ(s.trace.size(), 512u);
  EXPECT_EQ(s.trace.back(), 0.5f);
  ASSERT_FALSE(s.psd_frequency_hz.empty());
  std::size_t best = 0;
  for (std::size_t i = 0; i < s.psd[0].size(); ++i)
    if (s.psd[0][i] > s.psd[0][best]) best = i;
  EXPECT_DOUBLE_EQ(s.psd_frequency_hz[best], 200.0);  // bin width 6.25 Hz: 200 Hz is bin 32
}

TEST(LiveAnalysis, empty_until_data_arrives) {
  LiveAnalysis la(1000, 3);
  auto s = la.snapshot();
  EXPECT_TRUE(s.rms.empty());
  EXPECT_TRUE(s.psd.empty());
}
