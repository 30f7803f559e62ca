// compare::calibration_objective on hand-made sessions (real HDF5 files through
// daq::write_recording). With the floors off (dynamic range 300 dB, no noise floor) a
// simulated session that is the measured one times a gain g has every bin difference
// d_k = 20 log10 g exactly, so LSD = |20 log10 g|, the RMS level error = 20 log10 g and
// F = (w_s + w_r) (20 log10 g)^2 (docs/calibrate.md); identical sessions give F = 0.
// With the measured noise floor N (the band's lowest decile) added to the simulated PSD,
// identical sessions give d_k = 10 log10(1 + N / P_m,k) > 0: exactly 10 log10 2 at the
// decile bin, more below it, less above it (so the q + 1 = (n - 1) / 10 + 1 lowest bins
// of n have d_k >= 10 log10 2).
// Tolerance 1e-4 dB: the samples are float32 (relative rounding 6e-8 = 5e-7 dB).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "compare/calibration_noise_floor.hpp"
#include "compare/calibration_objective.hpp"
#include "daq/recording_writer.hpp"
#include "tests/support/temp_dir.hpp"

namespace pdrig::compare {
namespace {

/// Runs at 300 and 600 rpm, fill 0 (plus one at 88 % that must be ignored when the other
/// side has no partner for it): mesh tones and white noise on x, y, z, scaled by `gain`.
SessionAnalysis session(const test::TempDir& dir, const std::string& name, const std::string& source, double gain,
                        bool with_particles, double noise_rms = 0.05, unsigned seed = 7, double comb = 0) {
  daq::SessionInfo s;
  s.session_id = name;
  s.source = source;
  s.rig = {"test rig", 30, 90};
  daq::SensorInfo sensor;
  sensor.id = "cap";
  sensor.sample_rate_hz = 6400;
  sensor.axes = {"x", "y", "z"};
  s.sensors.push_back(sensor);
  std::vector<float> samples;
  std::vector<std::pair<double, double>> runs{{300, 0}, {600, 0}};
  if (with_particles) runs.push_back({600, 0.88});
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::mt19937_64 rng(seed + i);
    std::normal_distribution<double> noise(0.0, 1.0);
    daq::RunInfo run;
    run.label = "run" + std::to_string(i);
    run.sensor_id = "cap";
    run.speed_rpm = runs[i].first;
    run.filling_rate = runs[i].second;
    run.first_sample = static_cast<std::int64_t>(samples.size() / 3);
    run.sample_count = 8192;
    s.runs.push_back(run);
    const double fm = 30 * runs[i].first / 60;
    for (int n = 0; n < 8192; ++n) {
      const double t = n / 6400.0;
      // A comb of decaying lines (a response that is not stationary), every 50 Hz from 75 Hz.
      double decaying = 0;
      if (comb > 0)
        for (int j = 0; j < 96; ++j) decaying += comb * std::exp(-t / 2.0) * std::sin(2 * M_PI * (75 + 12.5 * j) * t + j);
      for (int a = 0; a < 3; ++a)
        samples.push_back(static_cast<float>(
            gain * ((a + 1) * std::sin(2 * M_PI * fm * t + a) + 0.3 * std::sin(4 * M_PI * fm * t) + decaying +
                    noise_rms * noise(rng))));
    }
  }
  daq::write_recording(dir / name, s, {samples});
  const config::AnalysisConfig analysis;  // named: GCC 12 saw a temporary's string as maybe uninitialised
  return analyze_session(dir / name, analysis);
}

ObjectiveOptions no_floors() {
  ObjectiveOptions o;
  o.dynamic_range_db = 300;
  o.noise_margin_db = -std::numeric_limits<double>::infinity();
  o.add_noise_floor = false;
  return o;
}

TEST(CalibrationObjective, identical_sessions_score_zero) {
  test::TempDir dir;
  // Two files written and analysed apart (the same samples, the other one labelled
  // simulated), so the runs are paired by speed and filling rate, not by identity.
  const auto m = session(dir, "m.h5", "measured", 1, true);
  const auto s = session(dir, "s.h5", "simulated", 1, true);
  ObjectiveOptions o;
  o.add_noise_floor = false;
  const auto v = calibration_objective(m, s, o);
  EXPECT_EQ(v.value, 0);
  ASSERT_EQ(v.groups.size(), 9u);  // 3 runs x 3 axes, each paired with its twin
  for (double r : v.residuals) EXPECT_EQ(r, 0);
}

TEST(CalibrationObjective, the_added_noise_floor_lifts_the_lowest_decile_by_3_db) {
  test::TempDir dir;
  const auto m = session(dir, "m.h5", "measured", 1, false);
  const auto s = session(dir, "s.h5", "simulated", 1, false);  // written apart, same samples
  ObjectiveOptions o = no_floors();
  o.add_noise_floor = true;
  const auto v = calibration_objective(m, s, o);
  ASSERT_EQ(v.groups.size(), 6u);
  const double three_db = 10 * std::log10(2.0);
  for (const auto& grp : v.groups) {
    const double scale = std::sqrt(o.spectrum_weight / static_cast<double>(grp.bins));
    std::size_t above = 0, at = 0;
    for (std::size_t k = 0; k < grp.bins; ++k) {
      const double d = v.residuals[grp.first_residual + k] / scale;
      EXPECT_GT(d, 0);
      if (d >= three_db - 1e-9) ++above;
      if (std::abs(d - three_db) < 1e-9) ++at;
    }
    EXPECT_EQ(above, (grp.bins - 1) / 10 + 1) << grp.measured_run << " " << grp.axis;
    EXPECT_GE(at, 1u) << grp.measured_run << " " << grp.axis;
    // The RMS is compared as sqrt(rms_s^2 + N fs / 2): the white noise's power over 0 to
    // Nyquist, N the decile bin's PSD (where d = 3 dB), fs = 6400 Hz.
    const auto& run = *std::find_if(m.runs.begin(), m.runs.end(),
                                    [&](const auto& r) { return r.run.label == grp.measured_run; });
    std::size_t ax = 0;
    while (run.axes[ax].axis != grp.axis) ++ax;
    std::vector<double> band;
    for (std::size_t k = 0; k < run.psd.frequency_hz.size(); ++k)
      if (run.psd.frequency_hz[k] >= 10) band.push_back(run.psd.value[ax][k]);
    std::nth_element(band.begin(), band.begin() + static_cast<std::ptrdiff_t>((band.size() - 1) / 10), band.end());
    const double n = band[(band.size() - 1) / 10];
    EXPECT_NEAR(v.residuals[grp.first_residual + grp.bins],
                10 * std::log10(1 + n * 3200 / (grp.rms_measured * grp.rms_measured)), 1e-6);
  }
}

TEST(CalibrationObjective, a_gain_gives_its_db_in_every_bin_and_the_weighted_sum) {
  test::TempDir dir;
  const auto m = session(dir, "m.h5", "measured", 1, true);
  const double g = 2.5, db = 20 * std::log10(g);
  const auto s = session(dir, "s.h5", "simulated", g, false);
  ObjectiveOptions o = no_floors();
  o.spectrum_weight = 2;
  o.rms_weight = 0.5;
  const auto v = calibration_objective(m, s, o);
  ASSERT_EQ(v.groups.size(), 6u);  // the 88 % run has no simulated partner
  for (const auto& grp : v.groups) {
    EXPECT_NEAR(grp.log_spectral_distance_db, db, 1e-4) << grp.measured_run << " " << grp.axis;
    EXPECT_NEAR(grp.rms_level_difference_db, db, 1e-4);
    EXPECT_GT(grp.bins, 400u);  // 10 Hz to 3200 Hz on 6.25 Hz bins
  }
  EXPECT_NEAR(v.value, 2.5 * db * db, 1e-3);
  // Only the x axis: the same per-group figures, G = 2.
  o.axes = {"x"};
  const auto vx = calibration_objective(m, s, o);
  ASSERT_EQ(vx.groups.size(), 2u);
  EXPECT_EQ(vx.groups[0].axis, "x");
  EXPECT_NEAR(vx.value, 2.5 * db * db, 1e-3);
}

TEST(CalibrationObjective, the_floor_limits_what_one_bin_can_cost) {
  test::TempDir dir;
  const auto m = session(dir, "m.h5", "measured", 1, false);
  const auto s = session(dir, "s.h5", "simulated", 1e-6, false);  // 120 dB too low
  ObjectiveOptions o;
  o.dynamic_range_db = 40;
  o.noise_margin_db = -std::numeric_limits<double>::infinity();
  o.add_noise_floor = false;  // the RMS floor alone (the noise's power would lift rms_s)
  const auto v = calibration_objective(m, s, o);
  for (const auto& grp : v.groups) {
    EXPECT_LE(grp.log_spectral_distance_db, 40 + 1e-9);    // every bin within the 40 dB floor
    EXPECT_NEAR(grp.rms_level_difference_db, -40, 1e-9);   // rms floored at rms_m 10^(-40/20)
  }
}


// Welch (1967, eq. 27) for the periodic Hann window at 50 % overlap: rho_1 =
// sum w(n) w(n + N/2) / sum w^2 = (N / 16) / (3 N / 8) = 1/6 exactly, no further overlap,
// so v(K) = (1 + 2 (1 - 1/K) / 36) / K; without overlap v(K) = 1 / K.
TEST(CalibrationNoiseFloor, welch_variance_factor_is_welchs_closed_form) {
  daq::Spectrum s;
  s.window = daq::WindowKind::hann;
  s.nperseg = 128;
  s.noverlap = 64;
  s.segments = 15;
  EXPECT_NEAR(welch_variance_factor(s), (1 + 2 * (14.0 / 15) / 36) / 15, 1e-12);
  s.noverlap = 0;
  EXPECT_NEAR(welch_variance_factor(s), 1.0 / 15, 1e-15);
}

// The verdict's quantile: F(0.99; 10, 10) = 4.849 and F(0.99; 5, 20) = 4.103 (tables of
// the F distribution, e.g. NIST/SEMATECH e-Handbook, section 1.3.6.7.3).
TEST(CalibrationNoiseFloor, the_verdicts_quantile_is_the_f_distributions) {
  EXPECT_NEAR(f_quantile_99(10, 10), 4.849, 1e-3);
  EXPECT_NEAR(f_quantile_99(5, 20), 4.103, 1e-3);
}

// What a perfect model scores: the tones without noise as the simulation (the objective
// adds the measured noise floor to it, as for any simulation), against tones plus white
// noise as the measurement. The floor estimated from the measurement (its noise PSD from
// the halves, the perfect model's score by replicas) must not lie below it by more than the verdict's statistical tolerance
// (q99 with the perfect model's and the floor's degrees of freedom), so the perfect
// model's fit is called "reaches"; a simulation 1 dB off (gain 10^(1/20)) must not be.
TEST(CalibrationNoiseFloor, a_perfect_model_scores_the_floor_and_a_wrong_one_does_not_reach) {
  test::TempDir dir;
  for (const double noise : {0.05, 0.3}) {
    const SessionAnalysis measured = session(dir, "m.h5", "measured", 1.0, false, noise, 11);
    const SessionAnalysis perfect = session(dir, "p.h5", "simulated", 1.0, false, 0.0);
    const SessionAnalysis off = session(dir, "o.h5", "simulated", std::pow(10.0, 1.0 / 20), false, 0.0);
    for (const bool estimated : {true, false}) {
    ObjectiveOptions o;
    o.estimated_noise = estimated;
    const NoiseFloor nf = measurement_noise_floor(measured, config::AnalysisConfig{}, o);
    o = with_estimated_noise(o, nf);
    const ObjectiveValue fit = calibration_objective(measured, perfect, o);
    ASSERT_GT(nf.value, 0);
    const double dof = objective_dof(fit);
    const double ratio = fit.value / nf.value;
    EXPECT_LE(ratio, f_quantile_99(dof, nf.dof)) << "noise " << noise << (estimated ? " estimated" : " decile")
                                                 << ": perfect " << fit.value << " floor " << nf.value;
    EXPECT_TRUE(noise_floor_verdict(fit, nf, o).reaches);
    const NoiseFloorVerdict wrong = noise_floor_verdict(calibration_objective(measured, off, o), nf, o);
    EXPECT_FALSE(wrong.reaches) << "noise " << noise << (estimated ? " estimated" : " decile");
    EXPECT_FALSE(wrong.excess.empty());
    }
  }
}

// The floor is an estimate of what a perfect model scores, not a bound: over 8 noise
// realisations (seeds 21..28) the mean floor must lie within a factor 1.5 of the perfect
// model's mean score. Here the perfect model's score is mostly its RMS terms (the tones
// fill 6 bins of 500; the RMS compared as sqrt(rms_s^2 + N fs / 2) with N the lowest decile,
// about 0.7 times the noise PSD), one number per run and axis, so the mean over 8 x 4
// groups has a relative standard deviation of about sqrt(2 / 32) = 0.25 of its own:
// 1.5 is two of those (measured: 0.96 and 0.85 at noise 0.05 and 0.3 with the decile noise
// model, 1.21 and 1.38 with the estimated one, whose replicas draw the estimate of N
// with its own scatter, which the RMS terms pay; the estimate rests on the bins where the
// response is weakest, fewer than the band's, so its scatter is larger than over the whole
// band, where it was 1.09 and 0.73). The noise PSD the
// floor rests on is the white noise's, 2 sigma^2 / fs (one-sided density of a white
// sequence of variance sigma^2 sampled at fs), within 3 times the relative standard
// deviation of its estimate, sqrt(2 / n_eff) per group (n_eff = `noise_dof`).
TEST(CalibrationNoiseFloor, the_floor_estimates_what_a_perfect_model_scores_and_the_noise_psd) {
  test::TempDir dir;
  for (const double noise : {0.05, 0.3}) {
    const SessionAnalysis perfect = session(dir, "p.h5", "simulated", 1.0, false, 0.0);
    for (const bool estimated : {true, false}) {
    ObjectiveOptions o;
    o.estimated_noise = estimated;
    double floor_sum = 0, perfect_sum = 0;
    for (unsigned seed = 21; seed <= 28; ++seed) {
      const SessionAnalysis measured = session(dir, "m.h5", "measured", 1.0, false, noise, seed);
      const NoiseFloor nf = measurement_noise_floor(measured, config::AnalysisConfig{}, o);
      floor_sum += nf.value;
      perfect_sum += calibration_objective(measured, perfect, with_estimated_noise(o, nf)).value;
      const double psd = 2 * noise * noise / 6400;
      for (const auto& g : nf.groups)
        EXPECT_NEAR(g.noise_psd / psd, 1.0, 3 * std::sqrt(2 / g.noise_dof))
            << "noise " << noise << " seed " << seed << " " << g.measured_run << " " << g.axis;
    }
    const char* model = estimated ? "estimated" : "decile";
    std::printf("noise %.2f, %s noise model: mean floor / mean perfect score = %.3f\n", noise, model,
                floor_sum / perfect_sum);
    EXPECT_GT(floor_sum / perfect_sum, 1 / 1.5) << "noise " << noise << " " << model << ": floor " << floor_sum / 8
                                                 << " perfect " << perfect_sum / 8;
    EXPECT_LT(floor_sum / perfect_sum, 1.5) << "noise " << noise << " " << model << ": floor " << floor_sum / 8
                                             << " perfect " << perfect_sum / 8;
    }
  }
}

// A response that is not stationary (docs/calibrate.md, "Noise floor and verdict", step 1):
// a comb of 96 lines every 12.5 Hz from 75 to 1262.5 Hz (the lower 40 % of the 3.2 kHz
// band), decaying with a 2 s time constant: the record's last two quarters differ in power
// by 1 - e^(-0.32 / 1) = 27 %, so P_A - P_B holds 0.27 P_r of response beside the noise.
// Each line stands about 700 times the noise PSD at its bin (0.1^2 / 2 over the Hann
// window's 1.5 bins of 6.25 Hz, against N = 2 sigma^2 / fs = 7.8e-7 at sigma 0.05), its
// skirts a few times N. Over all the band's bins the skirts' differences (not trimmed: a
// few times N) raised the estimate to 4.3-5.4 times N (before the bins were chosen by the
// first half); from the bins where the first half is weakest it must again be N within 3
// times its own relative standard deviation sqrt(2 / n_eff) (measured: 0.85-1.02), and a
// perfect model (the same lines and tones without noise) must reach the floor.
TEST(CalibrationNoiseFloor, the_noise_psd_of_a_record_that_is_not_stationary_is_the_noises) {
  test::TempDir dir;
  constexpr double noise = 0.05, comb = 0.1;
  const SessionAnalysis perfect = session(dir, "p.h5", "simulated", 1.0, false, 0.0, 7, comb);
  for (unsigned seed = 41; seed <= 43; ++seed) {
    const SessionAnalysis measured = session(dir, "m.h5", "measured", 1.0, false, noise, seed, comb);
    ObjectiveOptions o;
    const NoiseFloor nf = measurement_noise_floor(measured, config::AnalysisConfig{}, o);
    const double psd = 2 * noise * noise / 6400;
    for (const auto& g : nf.groups) {
      std::printf("seed %u %s %s: N / noise PSD = %.3f (dof %.1f)\n", seed, g.measured_run.c_str(), g.axis.c_str(),
                  g.noise_psd / psd, g.noise_dof);
      EXPECT_NEAR(g.noise_psd / psd, 1.0, 3 * std::sqrt(2 / g.noise_dof))
          << "seed " << seed << " " << g.measured_run << " " << g.axis;
    }
    const ObjectiveOptions with = with_estimated_noise(o, nf);
    const ObjectiveValue fit = calibration_objective(measured, perfect, with);
    EXPECT_TRUE(noise_floor_verdict(fit, nf, with).reaches)
        << "seed " << seed << ": perfect " << fit.value << " floor " << nf.value;
  }
}

// The noise model's bias (docs/calibrate.md, "Noise model"): a simulation g times the
// noise-free tones against tones plus white noise, the gain g fitted by the objective
// (a scan over g, then the vertex of the parabola through the lowest scan point and its
// neighbours), over 8 noise realisations. A perfect model's estimate must be unbiased:
// E[g] = 1. With N_add the decile, the RMS term compares g^2 ms_r + N_dec fs / 2 with
// ms_r + N fs / 2, so g^2 = 1 + (N - N_dec) fs / (2 ms_r): here the band is mostly noise,
// N_dec is about 0.7 N, and at noise 0.3 (N fs / 2 = 0.09, ms_r = 0.545 on x) g is pulled
// about 2 % high. With the estimated N the mean over the 8 seeds must lie within 4
// standard errors of 1 (the seeds' own scatter), and the decile's outside them (the test
// shows the bias is there to remove).
TEST(CalibrationNoiseFloor, the_estimated_noise_model_fits_a_perfect_model_without_bias) {
  test::TempDir dir;
  constexpr double noise = 0.3;
  std::vector<double> gains;
  std::vector<SessionAnalysis> sims;
  for (int i = -10; i <= 10; ++i) {
    gains.push_back(1 + 0.005 * i);
    sims.push_back(session(dir, "g" + std::to_string(i + 10) + ".h5", "simulated", gains.back(), false, 0.0));
  }
  for (const bool estimated : {true, false}) {
    std::vector<double> fitted;
    for (unsigned seed = 31; seed <= 38; ++seed) {
      const SessionAnalysis measured = session(dir, "m.h5", "measured", 1.0, false, noise, seed);
      ObjectiveOptions o;
      o.estimated_noise = estimated;
      o = with_estimated_noise(o, measurement_noise_floor(measured, config::AnalysisConfig{}, o));
      std::vector<double> f;
      for (const auto& s : sims) f.push_back(calibration_objective(measured, s, o).value);
      const std::size_t k = static_cast<std::size_t>(std::min_element(f.begin(), f.end()) - f.begin());
      ASSERT_GT(k, 0u) << "the scan's lowest point is on its edge";
      ASSERT_LT(k + 1, f.size()) << "the scan's lowest point is on its edge";
      const double h = gains[1] - gains[0], den = f[k - 1] - 2 * f[k] + f[k + 1];
      fitted.push_back(gains[k] + 0.5 * h * (f[k - 1] - f[k + 1]) / den);
    }
    double mean = 0, var = 0;
    for (double g : fitted) mean += g / fitted.size();
    for (double g : fitted) var += (g - mean) * (g - mean) / (fitted.size() - 1);
    const double se = std::sqrt(var / fitted.size());
    std::printf("%s noise model: fitted gain %.5f +- %.5f (standard error)\n", estimated ? "estimated" : "decile",
                mean, se);
    if (estimated) EXPECT_LT(std::abs(mean - 1), 4 * se) << mean << " +- " << se;
    else EXPECT_GT(std::abs(mean - 1), 4 * se) << mean << " +- " << se;
  }
}

}  // namespace
}  // namespace pdrig::compare
