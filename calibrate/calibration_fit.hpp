#pragma once
// The fit of `pdrig calibrate` (docs/calibrate.md) in the normalised coordinates
// u in [0, 1]^n of the parameters (calibrate/calibration_spec.hpp):
//  1. global: a space-filling design, the first `global_evaluations` points of a Sobol
//     sequence over [0, 1]^n (Boost.Random's sobol: low discrepancy, deterministic),
//     simulated as parallel batches (or NLopt's GN_DIRECT_L, GN_CRS2_LM or GN_ISRES);
//  2. local: NLopt LN_BOBYQA from each of `starts` distinct best candidates so far, to
//     `local_evaluations` or until u moves less than 1e-4;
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
// With a noise floor (compare/calibration_noise_floor.hpp) the std is reported only when
// the fit reaches it (else the curvature describes a local minimum or a model that
// cannot represent the data: no std, and why), and is then checked against the profile
// of the objective along each parameter: u_j moved by +-2 std_u,j with the other
// parameters moved to their conditional optimum of the linearised model, both points
// simulated; the rise of r^T r there, in units of c s^2, is 4 if the curvature's std is
// right, and std_profile = 2 std / sqrt(rise / 4) (the larger of the two sides). The two
// disagree when their ratio lies outside [1/1.5, 1.5]; then the parameter is not
// identifiable and has no std: the objective is not the quadratic well the curvature
// assumes, so neither number describes where the truth may lie (twin bench, 6 parameters,
// 1200 N m, set 4: two such std were 15.5 and 17.7 times short of the error).
// Starts in the best basin: local starts that ended within the verdict's statistical
// tolerance of the best objective (F_k <= F_best q99(dof, dof)).
#include <functional>
#include <string>
#include <vector>

#include "calibrate/calibration_problem.hpp"
#include "compare/calibration_noise_floor.hpp"

namespace pdrig::calibrate {

struct FitOptions {
  int global_evaluations = 0;  ///< 0: sobol: 2^ceil(log2(16 n)), else 15 (n + 1); -1: no global stage
  std::string global_algorithm = "sobol";  ///< sobol, direct-l (GN_DIRECT_L), crs2 (GN_CRS2_LM), isres (GN_ISRES)
  int local_evaluations = 0;   ///< per start; 0: 15 (n + 1); -1: no local stage
  double fd_step = 0.01;       ///< finite-difference step in u
  int refine_iterations = 8;   ///< Levenberg-Marquardt iterations after the local stage
  int starts = 0;              ///< local stages from this many distinct best candidates; 0: 3 + n / 3
  double start_separation = 0.1;  ///< in u (max norm) between starts
};

struct ParameterFit {
  double fitted = 0;            ///< value written (the initial one when not identifiable)
  double optimum = 0;           ///< where the optimiser ended
  double std = 0;               ///< NaN when not identifiable by sensitivity or the fit misses the floor
  double std_u = 0;             ///< in normalised coordinates
  double std_profile = 0;       ///< from the objective's profile (NaN when not checked)
  std::string std_check;        ///< "agrees", "disagrees" or "" (not checked)
  double std_curvature = 0;     ///< the curvature's std even where it is not reported (NaN: none)
  bool kept_initial = false;    ///< near-zero sensitivity: the written case keeps the initial value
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
  /// Cov_u, n x n in normalised coordinates, over the parameters reported with a std
  /// (identifiable); NaN in the rows and columns of the others.
  std::vector<std::vector<double>> covariance_u;
  /// Where each local start ended: (F, u), in start order.
  std::vector<std::pair<double, std::vector<double>>> local_minima;
  std::size_t starts_in_best_basin = 0;
  std::size_t design_points = 0;  ///< global stage candidates
  bool has_floor = false;
  compare::NoiseFloor floor;
  compare::NoiseFloorVerdict verdict;  ///< of `final`, when has_floor
};

/// progress(stage, evaluations so far, best objective so far)
using FitProgress = std::function<void(const std::string&, std::size_t, double)>;

/// `floor`: the measurement's noise floor (nullptr: no verdict, the std as the curvature gives it).
FitResult fit_parameters(CalibrationEvaluator& evaluator, const FitOptions& options, const FitProgress& progress = {},
                         const compare::NoiseFloor* floor = nullptr);

}  // namespace pdrig::calibrate
