#pragma once
// The fit of `pdrig calibrate` (docs/calibrate.md) in the normalised coordinates
// u in [0, 1]^n of the parameters (calibrate/calibration_spec.hpp):
//  1. global: a space-filling design, the first `global_evaluations` points of a Sobol
//     sequence over [0, 1]^n (Boost.Random's sobol: low discrepancy, deterministic),
//     simulated as parallel batches (or NLopt's GN_DIRECT_L, GN_CRS2_LM or GN_ISRES);
//     then (Sobol only) `zoom_levels` adaptive levels: at level l a Sobol design of
//     `zoom_points` points in a box of half-width w_l = s / 2^l (s = N^(-1/n), the first
//     design's spacing) round each of the `starts` best distinct candidates so far, so a
//     well narrower than the design's spacing next to a good candidate is sampled;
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
// The profile probes at max(2 std_u, fd_step): the curvature is a chord over +-fd_step and
// claims nothing about the objective at finer scales, where a rough objective's ripple
// would dispute a right std. A parameter j whose own profile agrees but which is
// correlated (rho_jk, from Cov_u) with a disputed k is disputed too when
// sqrt(1 - rho^2 + rho^2 R_k^2) lies outside [1/1.5, 1.5], R_k = k's profile std over its
// curvature std (a profile that does not rise: R_k >= the probe's distance over std_u,k):
// the std j would have, were k's marginal std R_k times the curvature's with the
// conditional spread of j given k unchanged (the Gaussian regression of j on k).
// Chaotic objective: with a floor, `reruns` reruns at the optimum (the ensemble key x
// (1 + 1e-9 k)); when one moves the objective by more than the floor the response is
// chaotic there, and the fit is judged by what the model can repeat: the reruns' mean
// objective against F_floor + D, D the objective between the realisations (each as the
// measurement would see it), under the same threshold; no std is reported (one
// trajectory's curvature does not say where the value may lie).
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
  int zoom_levels = 2;         ///< adaptive levels after the Sobol design (0: none)
  int zoom_points = 16;        ///< Sobol points per box and level
  int reruns = 8;              ///< reruns at the optimum that tell a chaotic objective (0: none)
};

/// The optimum's reruns (docs/calibrate.md, "Chaotic responses"): the objective of each
/// rerun (the ensemble key perturbed by 1e-9 relative: another realisation where the
/// response is chaotic), and, when one moves it by more than the noise floor, the model's
/// own scatter D (the objective between the realisations, each as the measurement would
/// see it: its PSD plus the measurement's noise PSD) that the fit is judged against too.
struct Repeatability {
  std::vector<double> objectives;  ///< F of each rerun [dB^2]
  double spread = 0;               ///< max |F_k - F_fit| [dB^2]
  bool chaotic = false;            ///< spread > the noise floor
  double model_scatter = 0;        ///< D, mean over ordered pairs of realisations [dB^2] (chaotic only)
  double repeat_mean = 0;          ///< mean_k F_k, what the model repeats [dB^2]
  double floor_with_scatter = 0;   ///< F_floor + D [dB^2]
  double ratio = 0;                ///< repeat_mean / floor_with_scatter
};

struct ParameterFit {
  double fitted = 0;            ///< value written (the initial one when not identifiable)
  double optimum = 0;           ///< where the optimiser ended
  double std = 0;               ///< NaN when not identifiable by sensitivity or the fit misses the floor
  double std_u = 0;             ///< in normalised coordinates
  double std_profile = 0;       ///< from the objective's profile (NaN when not checked)
  std::string std_check;        ///< "agrees", "disagrees", "trades-off" (agrees, but correlated with a disputed one) or ""
  double profile_step_u = 0;    ///< the profile's probe distance in u (the larger side); 0: not checked
  std::string trades_off_with;  ///< with std_check "trades-off": the disputed parameter's key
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
  std::size_t design_points = 0;  ///< global stage candidates (the first design and the zoom levels)
  std::size_t zoom_points = 0;    ///< of which in the adaptive levels
  bool has_floor = false;
  compare::NoiseFloor floor;
  compare::NoiseFloorVerdict verdict;  ///< of `final`, when has_floor (chaotic: of the reruns' mean, below)
  Repeatability repeat;                ///< when has_floor and reruns were run
  bool has_repeat = false;
};

/// progress(stage, evaluations so far, best objective so far)
using FitProgress = std::function<void(const std::string&, std::size_t, double)>;

/// `floor`: the measurement's noise floor (nullptr: no verdict, the std as the curvature gives it).
FitResult fit_parameters(CalibrationEvaluator& evaluator, const FitOptions& options, const FitProgress& progress = {},
                         const compare::NoiseFloor* floor = nullptr);

}  // namespace pdrig::calibrate
