#pragma once
// The noise floor of `pdrig calibrate`'s objective (docs/calibrate.md, "Noise floor"):
// what a perfect model would score on these measured data, estimated from the
// measurement itself. A perfect model's simulation is the response without the noise; its
// residuals come from what the measurement noise does to the Welch estimate (its scatter)
// and from the objective's own noise model (the simulation is compared as P_s + N, N the
// band's lowest decile, which is not the noise PSD: on a response that fills the band it
// lies above it). Both are reproduced by simulation once the noise PSD is known:
//  1. the white noise PSD N from two independent segments of the record, the two quarters
//     of its second half (a start-up transient enters neither; each analysed with the
//     whole run's Welch segment length: the same grid): their difference
//     P_A - P_B is a difference of noise realisations, of variance (v_A + v_B)(2 P_r N + N^2)
//     per bin (v the Welch variance factor, Welch 1967 eq. 27: for a mean of K segments
//     v(K) = (1 / K)(1 + 2 sum_{j=1}^{K-1} (1 - j / K) rho_j^2), rho_j the window's overlap
//     correlation; P_r the response's PSD), so the trimmed mean of the normalised squared
//     differences gives N (robust to bins where the record is not stationary);
//  2. replicas of the measured spectrum, P* = P_r + noise as a non-central chi-square with
//     the whole record's effective segments 1 / v(K), each scored as the objective scores a
//     simulation P_r (the replica's own decile, floors and RMS term); their mean is the floor.
// The floor's degrees of freedom (for the verdict's F test): 2 / its relative variance,
// that of the N estimate (2 / n_eff over the band's effectively independent bins) times
// the square of the floor's elasticity to N.
// The degrees of freedom of a fit's objective are its informative residuals (not floored
// on both sides; at most Satterthwaite's 3 (sum r^2)^2 / sum r^4 for residuals of unequal
// variance) divided by the variance inflation (1 + rho) / (1 - rho) of their lag-1
// autocorrelation rho within groups.

#include <cstddef>
#include <string>
#include <vector>

#include "compare/calibration_objective.hpp"

namespace pdrig::compare {

struct NoiseFloorGroup {
  std::string measured_run, axis;
  double speed_rpm = 0;
  double floor = 0;       ///< expected F_g of a perfect model [dB^2]
  double noise_psd = 0;   ///< N, the white noise PSD estimated from the halves [unit^2/Hz]
  double decile_psd = 0;  ///< the band's lowest decile, the objective's noise estimate [unit^2/Hz]
  double noise_dof = 0;   ///< degrees of freedom of N's estimate (effectively independent bins)
  double dof = 0;         ///< degrees of freedom of the floor's estimate
};

struct NoiseFloor {
  std::vector<NoiseFloorGroup> groups;  ///< in the objective's group order
  double value = 0;                     ///< mean_g floor_g [dB^2]
  double dof = 0;                       ///< sum of the groups'
  /// The group of this measured run and axis, or nullptr.
  const NoiseFloorGroup* group(const std::string& run, const std::string& axis) const {
    for (const auto& g : groups)
      if (g.measured_run == run && g.axis == axis) return &g;
    return nullptr;
  }
};

/// Effective degrees of freedom of an objective: informative residuals (those of groups
/// `first`..`last`-1; all when last = 0) over the lag-1 variance inflation.
double objective_dof(const ObjectiveValue& v, std::size_t first = 0, std::size_t last = 0);

/// The floor for `measured` (an analysis of the measured session's no-particle runs,
/// with `cfg`) and the objective options `o` (axes, band, weights). Throws
/// config::ConfigError naming the run when a quarter is too short for one Welch segment
/// of the whole run's length.
NoiseFloor measurement_noise_floor(const SessionAnalysis& measured, const config::AnalysisConfig& cfg,
                                   const ObjectiveOptions& o);

/// `o` with the noise model the floor assumes: with o.estimated_noise (and the noise added
/// at all), noise_psd holds each group's estimated noise PSD N_g, which the objective then
/// adds to the simulated PSD in place of the band's lowest decile (docs/calibrate.md,
/// "Noise model"); otherwise `o` as it is.
ObjectiveOptions with_estimated_noise(ObjectiveOptions o, const NoiseFloor& floor);

/// Whether a fit's objective reaches the floor (docs/calibrate.md, "Noise floor"): under
/// a perfect model F_fit / F_floor follows an F distribution with (dof_fit, dof_floor)
/// degrees of freedom; "reaches" when the ratio is at most its 99 % quantile. The groups
/// (run and axis) whose own ratio exceeds their own quantile carry the excess, largest
/// excess F_g - floor_g first.
struct NoiseFloorExcess {
  std::string measured_run, axis;
  double speed_rpm = 0;
  double objective = 0, floor = 0;  ///< F_g of the fit and floor_g [dB^2]
};

struct NoiseFloorVerdict {
  bool reaches = false;
  double ratio = 0;      ///< F_fit / F_floor
  double threshold = 0;  ///< the 99 % quantile the ratio is held to
  double dof_fit = 0;
  std::vector<NoiseFloorExcess> excess;
};

NoiseFloorVerdict noise_floor_verdict(const ObjectiveValue& fit, const NoiseFloor& floor, const ObjectiveOptions& o);

/// The one-sided 99 % quantile of the F distribution with (d1, d2) degrees of freedom:
/// F_final / F_floor above it rejects "a perfect model" at the 1 % level.
double f_quantile_99(double d1, double d2);

}  // namespace pdrig::compare
