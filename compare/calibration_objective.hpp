#pragma once
// The objective `pdrig calibrate` minimises (docs/calibrate.md): how far a simulated
// session's no-particle runs are from the measured ones, as a residual vector so that
// a least-squares view (Gauss-Newton curvature, parameter std) is available too.
//
// The runs are paired by compare_sessions (exact speed and filling rate), so the
// simulated sensor is whichever one compare pairs with the measured sensor. For each
// pair and each shared axis (a "group", g = 1..G), on the common grid of
// compare/session_comparison.hpp, over the band bins k = 1..n_g:
//   P~ = max(P, P_floor), P_floor = max(max_k P_m,k 10^(-dynamic_range_db / 10),
//                                     min(N 10^(noise_margin_db / 10), max_k P_m,k))
//   with N the measured noise floor, the lowest decile (10th percentile) of P_m,k
//   d_k = 10 log10(P~_s,k / P~_m,k)          [dB] = 20 log10 of the amplitude ratio
//   with P_s taken as P_s + N_add, N_add the measurement's estimated noise PSD where known
//   (ObjectiveOptions::noise_psd), else that decile (and rms_s as sqrt(rms_s^2 + N_add fs / 2))
//   LSD_g = sqrt(mean_k d_k^2)               [dB] log-spectral distance
//   L_g  = 20 log10(max(rms_s, rms_floor) / rms_m)  [dB], rms_floor = rms_m 10^(-dr/20)
// residuals r = { sqrt(w_spectrum / n_g) d_k } and { sqrt(w_rms) L_g } per group, and
//   F = sum r^2 / G = mean_g (w_spectrum LSD_g^2 + w_rms L_g^2)   [dB^2].
// The floor keeps bins where one spectrum is at its numerical noise (a deterministic
// simulation between its lines) or the measurement at its noise floor from counting with
// arbitrary dB values: only where the measured spectrum stands noise_margin_db above its
// noise floor and within dynamic_range_db of its peak do differences count fully (a
// simulation without noise compared with noisy data would otherwise be pulled up to the
// noise between its lines).

#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "compare/sensor_response.hpp"
#include "compare/session_comparison.hpp"

namespace pdrig::compare {

struct ObjectiveOptions {
  double band_low_hz = 10;   ///< analysis band [Hz]
  double band_high_hz = std::numeric_limits<double>::infinity();  ///< clipped to the common Nyquist
  double spectrum_weight = 1;   ///< w_spectrum on LSD^2
  double rms_weight = 1;        ///< w_rms on the squared RMS level difference
  double dynamic_range_db = 60; ///< spectra floored this far below the measured peak in the band
  double noise_margin_db = 10;  ///< and this far above the measured noise floor (lowest decile); -inf: off
  std::vector<std::string> axes;  ///< axes used; empty = every axis both runs have
  bool add_noise_floor = true;    ///< compare P_s + N (N: the measured noise floor) with P_m
  /// The noise model's N per (measured run label, axis) where the measurement's noise PSD
  /// has been estimated (NoiseFloorGroup::noise_psd, docs/calibrate.md "Noise model"); a
  /// group without an entry adds the band's lowest decile. The decile is a biased estimate
  /// of the noise (above it on a response that fills the band), and the bias pulls the
  /// optimum off the truth; the estimate is not.
  std::map<std::pair<std::string, std::string>, double> noise_psd;
  /// Whether `pdrig calibrate` fills noise_psd from the noise floor's estimate (and the
  /// floor's replicas model that objective): --noise-model estimated (default) or decile.
  bool estimated_noise = true;
  /// The measuring sensor's known response (--sensor-response; empty: none): the simulated
  /// PSD is compared as |H(f)|^2 P_s and its mean square as rms_s^2 sum_k |H_k|^2 P_s,k /
  /// sum_k P_s,k over its whole spectrum, as the sensor would have recorded that response.
  SensorResponse sensor_response;
};

/// One pair and axis.
struct ObjectiveGroup {
  std::string measured_run, simulated_run, axis;
  double speed_rpm = 0;
  std::size_t bins = 0;
  double log_spectral_distance_db = 0;  ///< LSD_g
  double rms_level_difference_db = 0;   ///< L_g
  double rms_measured = 0, rms_simulated = 0;
  std::size_t first_residual = 0;       ///< index of its first residual in `residuals`
};

struct ObjectiveValue {
  std::vector<double> residuals;  ///< r, in group order (spectral bins, then the RMS term)
  std::vector<ObjectiveGroup> groups;
  double value = 0;               ///< F [dB^2]
};

/// The index of `axis` among the run's axes (r.axes.size() when it has none of that name).
std::size_t axis_index(const daq::RunResult& r, const std::string& axis);
/// Whether the objective uses `axis` (every axis when o.axes is empty).
bool objective_uses_axis(const ObjectiveOptions& o, const std::string& axis);
/// The pairing the objective and its noise floor share: the band of `o`, exact partners
/// only, no mesh-harmonic metrics.
CompareOptions objective_compare_options(const ObjectiveOptions& o);

/// The measured band's levels (docs/calibrate.md, "Objective"): N, the lowest decile
/// (10th percentile) of the band bins `v`, and P_floor = max(peak 10^(-D/10),
/// min(N 10^(M/10), peak)); P_floor is the smallest positive double for an empty band
/// or a zero peak.
struct BandLevels {
  double noise_psd = 0;  ///< N
  double floor = 0;      ///< P_floor
};
BandLevels band_levels(std::vector<double> v, const ObjectiveOptions& o);

/// Welch's variance factor of a mean of K overlapping windowed segments (Welch 1967,
/// eq. 27): var(10 log10 P^) is proportional to
///   v(K) = (1 / K) (1 + 2 sum_{j=1}^{K-1} (1 - j / K) rho_j^2),
///   rho_j = sum_n w(n) w(n + j D) / sum_n w(n)^2  (window w, segment step D);
/// 1 / v(K) is the effective number of independent segments (1 / K for median averaging).
double welch_variance_factor(const daq::Spectrum& s);

/// Throws config::ConfigError for bad options, when no simulated run has an exact
/// partner, or when a requested axis is in no pair.
ObjectiveValue calibration_objective(const SessionAnalysis& measured, const SessionAnalysis& simulated,
                                     const ObjectiveOptions& options);

}  // namespace pdrig::compare
