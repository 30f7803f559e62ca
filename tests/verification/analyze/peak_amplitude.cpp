// Peak amplitudes reported by analyze_run for a pure sine anywhere between bins.
// Closed form: x(t) = A sin(2 pi f t) has peak amplitude A. The amplitude spectrum
// reads A * G(d) at the nearest bin, G the window's gain at offset d bins; analyze_run
// divides by G at the interpolated offset. Tolerances:
// - flat-top: G varies by < 0.12 % over the bin, so even a 0.14-bin interpolation
//   error moves the corrected value by well under 0.1 %: the 0.1 % bound;
// - Hann: interpolation error <= 0.016 bin (daq/analysis/peaks.hpp) times the Hann
//   gain slope (<= 0.6 per bin at d = 0.5) over G(0.5) = 0.849 gives <= 1.2 %: 1.5 %.
// Frequencies: the interpolated frequency within those bin errors (0.15 / 0.02 bins).

#include <gtest/gtest.h>

#include <cmath>

#include "daq/recording_writer.hpp"
#include "daq/run_analysis.hpp"
#include "daq/session_input.hpp"
#include "tests/support/temp_dir.hpp"

using namespace pdrig;

namespace {

double analyze_sine(const std::filesystem::path& dir, const std::string& window, double offset_bins,
                    double* freq_error_bins) {
  const double fs = 6400, A = 1.234;
  const std::size_t nperseg = 1024, frames = 16 * nperseg;
  const double df = fs / nperseg;
  const double f = (100 + offset_bins) * df;
  daq::SessionInfo s;
  s.session_id = "sine";
  daq::SensorInfo si;
  si.id = "s";
  si.sample_rate_hz = fs;
  si.axes = {"x"};
  si.unit = "m/s^2";
  s.sensors = {si};
  s.gaps = {{}};
  daq::RunInfo r;
  r.label = "sine";
  r.sensor_id = "s";
  r.sample_count = frames;
  s.runs = {r};
  std::vector<float> x(frames);
  for (std::size_t k = 0; k < frames; ++k) x[k] = static_cast<float>(A * std::sin(2 * M_PI * f * k / fs));
  const auto file = dir / ("sine-" + window + std::to_string(offset_bins) + ".h5");
  daq::write_recording(file, s, {x});

  config::AnalysisConfig cfg;
  cfg.welch.window = window;
  cfg.welch.nperseg = nperseg;
  daq::SessionInput in = daq::open_session_input(file, {}, {});
  daq::RunResult res = daq::analyze_run(in, 0, cfg);
  const auto& peaks = res.axes.at(0).peaks;
  EXPECT_FALSE(peaks.empty());
  if (peaks.empty()) return 0;
  *freq_error_bins = (peaks[0].frequency_hz - f) / df;
  return peaks[0].amplitude / A;
}

}  // namespace

TEST(PeakAmplitude, flattop_reads_a_sine_within_0p1_percent_anywhere_between_bins) {
  test::TempDir dir;
  for (double d : {0.0, 0.1, 0.25, 0.37, 0.5, 0.73, 0.9}) {
    double ferr = 0;
    const double ratio = analyze_sine(dir.path(), "flattop", d, &ferr);
    EXPECT_NEAR(ratio, 1.0, 1e-3) << "offset " << d << " bins";
    EXPECT_LT(std::abs(ferr), 0.15) << "offset " << d;
  }
}

TEST(PeakAmplitude, hann_scalloping_is_corrected_to_within_1p5_percent) {
  test::TempDir dir;
  for (double d : {0.0, 0.25, 0.5, 0.75}) {
    double ferr = 0;
    const double ratio = analyze_sine(dir.path(), "hann", d, &ferr);
    EXPECT_NEAR(ratio, 1.0, 0.015) << "offset " << d << " bins";
    EXPECT_LT(std::abs(ferr), 0.02) << "offset " << d;
  }
}
