// band_rms / velocity_rms on hand-built density spectra, where the integral is known.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "daq/analysis/band_rms.hpp"

using namespace pdrig::daq;

namespace {

// nperseg 100 at fs 1000: bins every 10 Hz, 0..500 Hz (51 bins), constant density p.
Spectrum flat(double p, std::size_t nperseg = 100) {
  Spectrum s;
  s.sample_rate_hz = 1000;
  s.nperseg = nperseg;
  s.scaling = Scaling::density;
  s.sample_unit = "m/s^2";
  const std::size_t nbins = nperseg / 2 + 1;
  for (std::size_t k = 0; k < nbins; ++k) s.frequency_hz.push_back(k * 1000.0 / nperseg);
  s.value.assign(2, std::vector<double>(nbins, p));
  s.value[1].assign(nbins, 4 * p);
  return s;
}

}  // namespace

TEST(BandRms, flat_density_integrates_to_density_times_width) {
  const Spectrum s = flat(0.01);
  // Whole bins 100..200 Hz: [95, 205] would be 11 bins; [100, 200] cuts bins 10 and 20
  // in half: 10 bins of width 10 -> 100 Hz.
  const BandRms r = band_rms(s, 100, 200);
  EXPECT_NEAR(r.rms[0], std::sqrt(0.01 * 100), 1e-14);
  EXPECT_NEAR(r.rms[1], std::sqrt(0.04 * 100), 1e-14);
  EXPECT_NEAR(r.vector_rms(), std::sqrt(0.05 * 100), 1e-14);
  EXPECT_EQ(r.unit, "m/s^2");
  // Partial bins: [101, 102] lies inside bin 10 (95..105): 1 Hz of it.
  EXPECT_NEAR(band_rms(s, 101, 102).rms[0], std::sqrt(0.01), 1e-14);
}

TEST(BandRms, full_range_is_sum_of_bins_times_bin_width) {
  // Parseval bookkeeping: DC and Nyquist bins are half-width with doubled density,
  // so 0..fs/2 gives sum_k P_k df.
  Spectrum s = flat(0.0);
  double total = 0;
  for (std::size_t k = 0; k < s.value[0].size(); ++k) {
    s.value[0][k] = 1.0 + k;
    total += (1.0 + k) * 10.0;
  }
  EXPECT_NEAR(band_rms(s, 0, 500).rms[0], std::sqrt(total), 1e-12);
  // Only the DC bin [0, 5 Hz] with density 2 P_0 = 2.
  EXPECT_NEAR(band_rms(s, 0, 5).rms[0], std::sqrt(2.0 * 5.0), 1e-14);
  // Only the Nyquist bin [495, 500] with density 2 P_50 = 102.
  EXPECT_NEAR(band_rms(s, 495, 500).rms[0], std::sqrt(102.0 * 5.0), 1e-12);
}

TEST(BandRms, odd_nperseg_has_no_nyquist_bin) {
  // nperseg 101: last bin k = 50 at 495.05 Hz is an ordinary (doubled) bin
  // covering up to fs/2 exactly.
  Spectrum s = flat(1.0, 101);
  const double df = 1000.0 / 101;
  EXPECT_NEAR(band_rms(s, 0, 500).rms[0], std::sqrt(51 * df), 1e-12);
}

TEST(BandRms, velocity_divides_each_bin_by_omega_squared_and_skips_dc) {
  Spectrum s = flat(0.0);
  s.value[0][0] = 1e6;  // DC: must not count (f = 0)
  s.value[0][16] = 0.5; // 160 Hz
  const BandRms v = velocity_rms(s, 0, 500);
  EXPECT_NEAR(v.rms[0], std::sqrt(0.5 * 10.0) / (2 * std::numbers::pi * 160), 1e-15);
  EXPECT_EQ(v.unit, "m/s");
}

TEST(BandRms, rejects_spectrum_scaling_and_bad_band) {
  Spectrum s = flat(1.0);
  EXPECT_THROW(band_rms(s, -1, 100), std::invalid_argument);
  EXPECT_THROW(band_rms(s, 100, 100), std::invalid_argument);
  try {
    band_rms(s, 10, 600);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hi_hz = 600"), std::string::npos) << e.what();
  }
  s.scaling = Scaling::spectrum;
  EXPECT_THROW(band_rms(s, 10, 100), std::invalid_argument);
  EXPECT_THROW(velocity_rms(s, 10, 100), std::invalid_argument);
}

TEST(BandRms, integrated_unit_names) {
  EXPECT_EQ(integrated_unit("m/s^2"), "m/s");
  EXPECT_EQ(integrated_unit("m/s"), "m");
  EXPECT_EQ(integrated_unit("V"), "V*s");
}
