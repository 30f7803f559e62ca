// compare::SensorResponse and its use in calibration_objective (pdrig calibrate
// --sensor-response, docs/calibrate.md). The closed forms checked:
// - the gain between table rows is linear in frequency: |H(f)| = h0 + (f - f0) (h1 - h0) / (f1 - f0),
//   held at the end rows outside the table, and power_gain = |H|^2;
// - a "measured" session that is the simulated one seen through a flat gain h_a per axis
//   (samples times h_a) is matched exactly by the simulation through a table of h_a: every
//   bin difference d_k = 10 log10(h_a^2 P / (h_a^2 P)) = 0 and the RMS term
//   20 log10(rms_s sqrt(h_a^2) / (h_a rms_s)) = 0; without the table d_k = -20 log10 h_a in
//   every bin and the RMS term is the same, so F = 2 (20 log10 h_a)^2 averaged over the axes;
// - a table that is not flat: identical sessions give d_k = 20 log10 |H(f_k)| in each bin.
// Tolerance 1e-4 dB: the samples are float32 (relative rounding 6e-8 = 5e-7 dB).
#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "compare/calibration_objective.hpp"
#include "compare/sensor_response.hpp"
#include "config/params.hpp"
#include "daq/recording_writer.hpp"
#include "tests/support/temp_dir.hpp"

namespace pdrig::compare {
namespace {

std::filesystem::path write_text(const test::TempDir& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}

/// One run at 600 rpm, fill 0: two tones and white noise per axis, axis a scaled by gain[a].
SessionAnalysis tones(const test::TempDir& dir, const std::string& name, const std::string& source,
                      const std::vector<double>& gain) {
  daq::SensorInfo sensor;
  std::tie(sensor.id, sensor.sample_rate_hz) = std::make_tuple("cap", 6400.0);
  sensor.axes = {"x", "y", "z"};
  daq::RunInfo run;
  std::tie(run.label, run.sensor_id, run.speed_rpm, run.filling_rate) = std::make_tuple("run0", "cap", 600.0, 0.0);
  run.first_sample = 0;
  run.sample_count = 8192;
  daq::SessionInfo s;
  std::tie(s.session_id, s.source) = std::make_tuple(name, source);
  s.rig = {"test rig", 30, 90};
  s.sensors = {sensor};
  s.runs = {run};
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<float> samples;
  for (int n = 0; n < 8192; ++n) {
    const double t = n / 6400.0;
    for (int a = 0; a < 3; ++a)
      samples.push_back(static_cast<float>(
          gain[a] * (std::sin(2 * M_PI * 300 * t + a) + 0.2 * std::sin(2 * M_PI * 1700 * t) + 0.05 * noise(rng))));
  }
  daq::write_recording(dir / name, s, {samples});
  const config::AnalysisConfig analysis;  // named: GCC 12 warns on a temporary's strings
  return analyze_session(dir / name, analysis);
}

/// Options with the floors off: every bin and the RMS term count as they are.
ObjectiveOptions floors_off() {
  ObjectiveOptions o;
  std::tie(o.dynamic_range_db, o.noise_margin_db, o.add_noise_floor) =
      std::make_tuple(300.0, -std::numeric_limits<double>::infinity(), false);
  return o;
}

TEST(SensorResponse, interpolates_linearly_and_holds_the_end_rows) {
  test::TempDir dir;
  const auto r = load_sensor_response(
      write_text(dir, "h.csv", "# a comment\nfrequency_hz, x, y\n100,1,2\n300,3,2\n\n1000,5,0.5\n"));
  EXPECT_DOUBLE_EQ(r.power_gain("x", 200), 2.0 * 2.0);   // halfway between 1 and 3
  EXPECT_DOUBLE_EQ(r.power_gain("x", 650), 4.0 * 4.0);   // halfway between 3 and 5
  EXPECT_DOUBLE_EQ(r.power_gain("x", 50), 1.0);          // held below the first row
  EXPECT_DOUBLE_EQ(r.power_gain("y", 5000), 0.25);       // held above the last
  EXPECT_TRUE(r.has_axis("y"));
  EXPECT_FALSE(r.has_axis("z"));
}

TEST(SensorResponse, bad_tables_are_errors_naming_the_file_and_line) {
  test::TempDir dir;
  auto message = [&](const std::string& text) {
    try {
      load_sensor_response(write_text(dir, "bad.csv", text));
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("f,x\n1,1\n").find("bad.csv:1: expected the header frequency_hz"), std::string::npos);
  EXPECT_NE(message("frequency_hz,x\n10,1\n10,1\n").find("bad.csv:3: frequency 10 Hz does not increase"),
            std::string::npos);
  EXPECT_NE(message("frequency_hz,x,y\n10,1\n").find("bad.csv:2: 2 values, expected 3"), std::string::npos);
  EXPECT_NE(message("frequency_hz,x\n10,abc\n").find("bad.csv:2: 'abc' is not a finite number"), std::string::npos);
  EXPECT_NE(message("frequency_hz,x\n10,-1\n").find("bad.csv:2: gain -1 of axis x is negative"), std::string::npos);
  EXPECT_NE(message("frequency_hz,x\n").find("no sensor response rows"), std::string::npos);
  EXPECT_NE(message("frequency_hz,x,x\n1,1,1\n").find("repeated"), std::string::npos);
  try {
    load_sensor_response(dir / "missing.csv");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv: cannot open"), std::string::npos);
  }
}

TEST(SensorResponse, a_flat_gain_per_axis_is_matched_exactly_through_the_table) {
  test::TempDir dir;
  const std::vector<double> h{1.5, 0.8, 1.0};
  const auto m = tones(dir, "m.h5", "measured", h);
  const auto s = tones(dir, "s.h5", "simulated", {1, 1, 1});
  ObjectiveOptions o = floors_off();
  const auto without = calibration_objective(m, s, o);
  double expected = 0;
  for (double g : h) expected += 2 * std::pow(20 * std::log10(g), 2) / 3;
  EXPECT_NEAR(without.value, expected, 1e-4 * 2 * 20 * std::log10(1.5));
  o.sensor_response = load_sensor_response(write_text(dir, "h.csv", "frequency_hz,x,y,z\n0,1.5,0.8,1\n3200,1.5,0.8,1\n"));
  const auto with = calibration_objective(m, s, o);
  for (double r : with.residuals) EXPECT_NEAR(r, 0, 1e-4);
  for (const auto& g : with.groups) EXPECT_NEAR(g.rms_level_difference_db, 0, 1e-4) << g.axis;
}

TEST(SensorResponse, identical_sessions_differ_by_the_tables_gain_in_each_bin) {
  test::TempDir dir;
  const auto m = tones(dir, "m.h5", "measured", {1, 1, 1});
  const auto s = tones(dir, "s.h5", "simulated", {1, 1, 1});
  ObjectiveOptions o = floors_off();
  o.sensor_response = load_sensor_response(write_text(dir, "h.csv", "frequency_hz,x,y,z\n0,1,1,1\n3200,2,1,0.5\n"));
  const auto v = calibration_objective(m, s, o);
  const auto& f = m.runs[0].psd.frequency_hz;
  for (const auto& g : v.groups) {
    const double scale = std::sqrt(o.spectrum_weight / static_cast<double>(g.bins));
    const double end = g.axis == "x" ? 2 : g.axis == "y" ? 1 : 0.5;
    std::size_t k = 0;
    for (double fk : f) {
      if (fk < o.band_low_hz) continue;
      const double d = v.residuals[g.first_residual + k++] / scale;
      EXPECT_NEAR(d, 20 * std::log10(1 + (end - 1) * fk / 3200), 1e-4) << g.axis << " at " << fk << " Hz";
    }
    EXPECT_EQ(k, g.bins);
  }
  // An axis the table lacks is an error naming the file and the axis.
  o.sensor_response = load_sensor_response(write_text(dir, "xy.csv", "frequency_hz,x,y\n0,1,1\n"));
  try {
    calibration_objective(m, s, o);
    ADD_FAILURE() << "no error for a missing axis";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("xy.csv: no column for axis z"), std::string::npos);
  }
}

}  // namespace
}  // namespace pdrig::compare
