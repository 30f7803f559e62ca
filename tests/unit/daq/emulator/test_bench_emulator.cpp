#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <vector>

#include "config/params.hpp"
#include "daq/emulator/bench_emulator.hpp"

using pdrig::config::ConfigError;
using pdrig::daq::BenchEmulator;
using pdrig::daq::CounterNormal;
using pdrig::daq::EmulatorConfig;
using pdrig::daq::predicted_rms;

namespace {

std::vector<float> generate(const EmulatorConfig& c, std::size_t frames, std::size_t block) {
  BenchEmulator emu(c);
  std::vector<float> out(3 * frames);
  std::size_t done = 0;
  while (done < frames) {
    const std::size_t n = std::min(block, frames - done);
    const std::size_t got = emu.read(std::span<float>(out.data() + 3 * done, 3 * n));
    EXPECT_EQ(got, n);
    if (got == 0) break;
    done += got;
  }
  return out;
}

std::vector<float> generate(const EmulatorConfig& c, std::size_t frames) {
  return generate(c, frames, frames);
}

std::array<double, 3> axis_rms(const std::vector<float>& s) {
  std::array<double, 3> ms{};
  for (std::size_t i = 0; i < s.size(); ++i) ms[i % 3] += double(s[i]) * s[i];
  for (double& v : ms) v = std::sqrt(v / (s.size() / 3));
  return ms;
}

double vector_rms(const std::vector<float>& s) {
  double ms = 0;
  for (float v : s) ms += double(v) * v;
  return std::sqrt(ms / (s.size() / 3));
}

EmulatorConfig noise_only() {
  EmulatorConfig c;
  c.mesh_amplitude_m_per_s2 = 0;
  c.imbalance_amplitude_m_per_s2 = 0;
  c.resonance_rms_m_per_s2 = 0;
  return c;
}

EmulatorConfig resonance_only() {
  EmulatorConfig c;
  c.mesh_amplitude_m_per_s2 = 0;
  c.imbalance_amplitude_m_per_s2 = 0;
  c.noise_std_m_per_s2 = 0;
  c.speed_rpm = c.reference_speed_rpm;  // so the resonance RMS is resonance_rms_m_per_s2 * gain
  return c;
}

std::string error_of(const EmulatorConfig& c) {
  try {
    BenchEmulator emu(c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(BenchEmulator, describes_itself_as_a_synthetic_three_axis_source_in_m_per_s2) {
  EmulatorConfig c;
  c.speed_rpm = 300;
  c.filling_rate = 0.88;
  c.seed = 42;
  BenchEmulator emu(c);
  const auto& info = emu.info();
  EXPECT_EQ(info.format, "emulator");
  EXPECT_EQ(info.unit, "m/s^2");
  EXPECT_EQ(info.axes, (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(info.sample_rate_hz, 6400);
  ASSERT_TRUE(info.speed_rpm.has_value());
  EXPECT_EQ(*info.speed_rpm, 300);
  EXPECT_FALSE(info.frame_count.has_value());
  EXPECT_EQ(info.notes.at("synthetic"), "true");
  EXPECT_EQ(info.notes.at("seed"), "42");
  EXPECT_EQ(info.notes.at("mesh_frequency_hz"), "150");
  EXPECT_NE(info.origin.find("synthetic"), std::string::npos);
  EXPECT_DOUBLE_EQ(emu.attenuation(), pdrig::daq::damper_attenuation(300, 0.88));
}

TEST(BenchEmulator, streaming_in_blocks_of_1_7_and_4096_frames_gives_bit_identical_samples) {
  EmulatorConfig c;
  c.speed_rpm = 1000;
  c.filling_rate = 0.88;
  c.seed = 7;
  const std::size_t frames = 3 * 4096 + 5;
  const std::vector<float> whole = generate(c, frames);
  for (std::size_t block : {1u, 7u, 4096u}) {
    const std::vector<float> blocked = generate(c, frames, block);
    EXPECT_EQ(std::memcmp(whole.data(), blocked.data(), whole.size() * sizeof(float)), 0)
        << "block " << block;
  }
}

TEST(BenchEmulator, same_seed_gives_same_samples_and_another_seed_only_different_noise) {
  EmulatorConfig c;
  c.speed_rpm = 600;
  c.filling_rate = 0.6;
  const std::size_t frames = 8192;
  c.seed = 1;
  const std::vector<float> a = generate(c, frames), b = generate(c, frames);
  c.seed = 2;
  const std::vector<float> d = generate(c, frames);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);

  std::size_t differing = 0;
  std::vector<float> diff(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    differing += a[i] != d[i];
    diff[i] = a[i] - d[i];
  }
  EXPECT_GT(differing, a.size() * 99 / 100);
  // Deterministic lines are the same, so a - d holds only the two independent random
  // parts: RMS sqrt(2 (sigma^2 + resonance^2)) per axis. 10 % covers the resonance's
  // narrow band over 1.28 s (relative standard error of its mean square ~ 5 %).
  const auto p = predicted_rms(c);
  EmulatorConfig no_lines = c;
  no_lines.mesh_amplitude_m_per_s2 = 0;
  no_lines.imbalance_amplitude_m_per_s2 = 0;
  const auto random_part = predicted_rms(no_lines);
  const auto measured = axis_rms(diff);
  for (int axis = 0; axis < 3; ++axis)
    EXPECT_NEAR(measured[axis], std::sqrt(2.0) * random_part.axis_m_per_s2[axis],
                0.10 * std::sqrt(2.0) * random_part.axis_m_per_s2[axis])
        << "axis " << axis << " (total RMS " << p.axis_m_per_s2[axis] << ")";
}

TEST(BenchEmulator, noise_floor_matches_its_configured_standard_deviation) {
  // Noise only, N = 3 x 100000 independent normals. Standard errors: mean sigma/sqrt(N)
  // = 9e-5, sample std sigma/sqrt(2N) = 6.5e-5 (0.13 %), excess kurtosis sqrt(24/N) =
  // 0.009. Tolerances are 5 standard errors; lag-1 and cross-axis correlation 5/sqrt(N').
  EmulatorConfig c = noise_only();
  c.seed = 3;
  const std::size_t frames = 100000;
  const std::vector<float> s = generate(c, frames);
  const double n = double(s.size()), sigma = c.noise_std_m_per_s2;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (float v : s) {
    sum += v;
    sum2 += double(v) * v;
    sum4 += std::pow(double(v), 4);
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 5 * sigma / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(var), sigma, 5 * sigma / std::sqrt(2 * n));
  EXPECT_NEAR(sum4 / n / (var * var), 3.0, 5 * std::sqrt(24 / n));

  double lag1 = 0, xy = 0;
  for (std::size_t f = 0; f + 1 < frames; ++f) {
    lag1 += double(s[3 * f]) * s[3 * (f + 1)];
    xy += double(s[3 * f]) * s[3 * f + 1];
  }
  EXPECT_LT(std::abs(lag1 / frames / var), 5 / std::sqrt(double(frames)));
  EXPECT_LT(std::abs(xy / frames / var), 5 / std::sqrt(double(frames)));
}

TEST(BenchEmulator, resonance_rms_matches_its_configured_value_per_axis) {
  // 64000 frames (10 s). The resonator's correlation time makes the mean square's
  // relative standard error sqrt(2 sum rho_k^2 / N) ~ 1.8 % (0.9 % in RMS); tolerance 5 %.
  EmulatorConfig c = resonance_only();
  const std::vector<float> s = generate(c, 64000);
  const auto rms = axis_rms(s);
  for (int axis = 0; axis < 3; ++axis) {
    const double expected = c.resonance_rms_m_per_s2 * c.resonance_axis_gains[axis];
    EXPECT_NEAR(rms[axis], expected, 0.05 * expected) << "axis " << axis;
  }
}

TEST(BenchEmulator, resonance_is_stationary_from_the_first_frame) {
  // Mean square of frames 0..63 over 400 seeds and 3 axes (each normalised by its
  // gain): standard error ~ 0.8 % in RMS. A resonator started at rest would read ~8 %
  // low here (variance 1 - r^(2n), r = 0.948); tolerance 4 %.
  EmulatorConfig c = resonance_only();
  double ms = 0;
  std::size_t count = 0;
  for (std::uint64_t seed = 0; seed < 400; ++seed) {
    c.seed = seed;
    const std::vector<float> s = generate(c, 64);
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double v = s[i] / (c.resonance_rms_m_per_s2 * c.resonance_axis_gains[i % 3]);
      ms += v * v;
      ++count;
    }
  }
  EXPECT_NEAR(std::sqrt(ms / count), 1.0, 0.04);
}

TEST(BenchEmulator, rms_over_1_28_s_is_smallest_at_88_percent_at_every_speed) {
  // Each run has its own seed, as separate runs on a bench would have their own noise.
  const std::vector<double> fills = {0, 0.6, 0.7, 0.8, 0.85, 0.87, 0.88, 0.89, 0.9, 0.91, 0.92, 0.95};
  const std::size_t frames = 8192;  // 1.28 s at 6400 Hz
  std::ostringstream table;
  table << "vector RMS [m/s^2] over 1.28 s\n  rpm ";
  for (double f : fills) table << std::setw(6) << f;
  table << "  dB(0->0.88)\n";
  std::uint64_t seed = 100;
  for (double speed : {300.0, 600.0, 1000.0}) {
    std::vector<double> rms;
    for (double fill : fills) {
      EmulatorConfig c;
      c.speed_rpm = speed;
      c.filling_rate = fill;
      c.seed = seed++;
      rms.push_back(vector_rms(generate(c, frames)));
      EXPECT_NEAR(rms.back(), predicted_rms(c).vector_m_per_s2, 0.02 * rms.back())
          << speed << " rpm, fill " << fill;
    }
    const auto best = std::min_element(rms.begin(), rms.end()) - rms.begin();
    EXPECT_EQ(fills[best], 0.88) << speed << " rpm";
    const double at88 = rms[6];
    // Margin over the neighbours: >= 5 % of the RMS, far above the run-to-run scatter
    // between seeds (standard deviation 0.05-0.1 % of the RMS, measured over 200 seeds).
    EXPECT_GT(rms[5], 1.05 * at88) << speed << " rpm, 0.87";
    EXPECT_GT(rms[7], 1.05 * at88) << speed << " rpm, 0.89";
    const double reduction_db = 20 * std::log10(rms[0] / at88);
    EXPECT_GT(reduction_db, 3.0) << speed << " rpm";
    EXPECT_LT(reduction_db, 8.0) << speed << " rpm";
    table << std::setw(5) << int(speed) << " ";
    for (double r : rms) table << std::setw(6) << std::fixed << std::setprecision(3) << r;
    table << std::setw(8) << std::setprecision(2) << reduction_db << "\n";
    table.unsetf(std::ios::fixed);
  }
  std::cout << table.str();
}

TEST(BenchEmulator, stops_after_frame_count) {
  EmulatorConfig c;
  c.frame_count = 100;
  BenchEmulator emu(c);
  EXPECT_EQ(emu.info().frame_count, std::optional<std::uint64_t>(100));
  std::vector<float> buf(3 * 64);
  EXPECT_EQ(emu.read(buf), 64u);
  EXPECT_EQ(emu.read(buf), 36u);
  EXPECT_EQ(emu.read(buf), 0u);
  EXPECT_EQ(emu.frames_read(), 100u);
}

TEST(BenchEmulator, rejects_a_buffer_that_is_not_whole_frames) {
  BenchEmulator emu(EmulatorConfig{});
  std::vector<float> buf(10);
  EXPECT_THROW(emu.read(buf), std::invalid_argument);
}

TEST(BenchEmulator, rejects_filling_rate_given_in_per_cent) {
  EmulatorConfig c;
  c.filling_rate = 88;
  EXPECT_EQ(error_of(c), "emulator.filling_rate = 88: must be in [0, 1] (fraction, not per cent)");
}

TEST(BenchEmulator, rejects_a_speed_whose_lines_would_alias) {
  EmulatorConfig c;
  c.speed_rpm = 2200;  // 3 fm + f1 = 3336.7 Hz > 3200 Hz
  const std::string msg = error_of(c);
  EXPECT_EQ(msg.rfind("emulator.speed_rpm = 2200: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("fs/2 = 3200 Hz"), std::string::npos) << msg;
  c.speed_rpm = 2000;
  EXPECT_EQ(error_of(c), "(no error)");
}

TEST(BenchEmulator, rejects_resonance_at_or_above_nyquist) {
  EmulatorConfig c;
  c.resonance_frequency_hz = 3200;
  EXPECT_EQ(error_of(c), "emulator.resonance_frequency_hz = 3200: must be < fs/2 = 3200 Hz");
}

TEST(CounterNormal, value_depends_only_on_seed_stream_and_index) {
  const CounterNormal a(5, 0), b(5, 0), other_stream(5, 1), other_seed(6, 0);
  const auto late = a.pair(1000000);
  (void)a.pair(3);
  EXPECT_EQ(b.pair(1000000), late);
  EXPECT_NE(other_stream.pair(1000000), late);
  EXPECT_NE(other_seed.pair(1000000), late);
}
