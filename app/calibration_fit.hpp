#pragma once
// The fit of `pdrig calibrate` (docs/calibrate.md) in the normalised coordinates
// u in [0, 1]^n of the parameters (app/calibration_spec.hpp):
//  1. global: NLopt GN_DIRECT_L (locally biased DIRECT, deterministic, bounded) for
//     `global_evaluations` candidates;
//  2. local: NLopt LN_BOBYQA from the best candidate so far, to `local_evaluations` or
//     until u moves less than 1e-6;
//  3. refinement: Levenberg-Marquardt on the residual vector (F is a sum of squares) for
//     up to `refine_iterations` steps, each from the Jacobian J = dr/du by central
//     differences (step `fd_step`, one-sided at a bound), all 2n candidates of a Jacobian
//     in one parallel batch; stops when F gains less than 1e-4 relative or no step helps.
//     The last Jacobian gives the curvature.
// NLopt's algorithms ask for one candidate at a time; each candidate's speeds are
// simulated in parallel, and the Jacobian's candidates all together.
// Sensitivity of parameter j: S_j = |J_j| / sqrt(G) [dB per bound range] (G groups of the
// objective): the RMS change of the residuals over the whole bound range, to first order.
// Std: Cov_u = c s^2 (J^T J)^-1 over the sensitive parameters, s^2 = r^T r / (m - n)
// the residual variance (m residuals), c = (1 + rho) / (1 - rho) >= 1 the variance
// inflation of a lag-1 autocorrelation rho of the residuals within each group
// (neighbouring spectral bins are not independent: window leakage, Welch overlap);
// std_j = |d value / d u_j| sqrt(Cov_u,jj) in the parameter's unit (delta method).
// Not identifiable: S_j < 1e-3 dB or S_j < 1e-3 max_k S_k (near-zero sensitivity: the
// written case keeps the initial value), std_u,j > 0.25 (the data do not pin it within a
// quarter of its bounds), or the optimum within 1e-3 of a bound in u (the bound, not the
// data, set the value: the fit wants it beyond); the last two write the optimum, flagged.
#include <functional>
#include <string>
#include <vector>

#include "app/calibration_problem.hpp"

namespace pdrig::app {

struct FitOptions {
  int global_evaluations = 0;  ///< 0: 15 (n + 1); -1: no global stage
  std::string global_algorithm = "direct-l";  ///< direct-l (GN_DIRECT_L), crs2 (GN_CRS2_LM), isres (GN_ISRES)
  int local_evaluations = 0;   ///< per start; 0: 15 (n + 1); -1: no local stage
  double fd_step = 0.01;       ///< finite-difference step in u
  int refine_iterations = 8;   ///< Levenberg-Marquardt iterations after the local stage
  int starts = 3;              ///< local stages from this many distinct best candidates
  double start_separation = 0.1;  ///< in u (max norm) between starts
};

struct ParameterFit {
  double fitted = 0;            ///< value written (the initial one when not identifiable)
  double optimum = 0;           ///< where the optimiser ended
  double std = 0;               ///< NaN when not identifiable by sensitivity
  double std_u = 0;             ///< in normalised coordinates
  double sensitivity_db = 0;    ///< S_j
  bool identifiable = true;
  std::string at_bound;         ///< "lower" or "upper" when the optimum is on that bound, else ""
  std::string note;             ///< why not, when not
};

struct FitResult {
  std::vector<ParameterFit> parameters;
  Evaluation initial, final;    ///< at the initial values and at the written values
  std::size_t evaluations = 0;
  std::size_t failed = 0;       ///< candidates whose simulation failed (scored as very bad)
  double residual_variance = 0, inflation = 1;
  /// Where each local start ended: (F, u), in start order.
  std::vector<std::pair<double, std::vector<double>>> local_minima;
};

/// progress(stage, evaluations so far, best objective so far)
using FitProgress = std::function<void(const std::string&, std::size_t, double)>;

FitResult fit_parameters(CalibrationEvaluator& evaluator, const FitOptions& options, const FitProgress& progress = {});

}  // namespace pdrig::app
