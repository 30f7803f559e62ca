#include "calibrate/calibration_fit.hpp"

#include <Eigen/Dense>
#include <boost/random/sobol.hpp>
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>

#include "config/value_text.hpp"

namespace pdrig::calibrate {

namespace {

constexpr double failed_objective = 1e12;  // a candidate the simulator cannot run

struct Search {
  CalibrationEvaluator& evaluator;
  const FitProgress& progress;
  std::string stage;
  std::vector<double> best_u;
  double best = std::numeric_limits<double>::infinity();
  std::size_t failed = 0;
  std::vector<std::pair<double, std::vector<double>>> history;  ///< every candidate scored: (F, u)
  std::vector<double> run_best_u;  ///< best of the current NLopt run
  double run_best = std::numeric_limits<double>::infinity();
  std::optional<Evaluation> run_best_evaluation;  ///< its evaluation (not simulated again)

  void record(double f, const std::vector<double>& u) {
    history.emplace_back(f, u);
    if (f < run_best) {
      run_best = f;
      run_best_u = u;
    }
    if (f < best) {
      best = f;
      best_u = u;
    }
    if (progress) progress(stage, evaluator.evaluations(), best);
  }

  double score(const std::vector<double>& u) {
    auto e = evaluator.evaluate({u});
    const double f = e[0].failed ? failed_objective : e[0].objective.value;
    if (e[0].failed) ++failed;
    const bool improves = !e[0].failed && f < run_best;
    record(f, u);
    if (improves) run_best_evaluation = std::move(e[0]);
    return f;
  }
};

/// Up to `count` starting points for the local stage: the best candidates scored so far,
/// each at least `separation` (max norm in u) from those already taken, so that the
/// starts lie in different wells of a rough objective rather than on one slope.
std::vector<std::vector<double>> distinct_starts(std::vector<std::pair<double, std::vector<double>>> history,
                                                 std::size_t count, double separation) {
  std::stable_sort(history.begin(), history.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::vector<double>> starts;
  for (const auto& [f, u] : history) {
    if (starts.size() >= count || f >= failed_objective) break;
    bool distinct = true;
    for (const auto& v : starts) {
      double d = 0;
      for (std::size_t j = 0; j < u.size(); ++j) d = std::max(d, std::abs(u[j] - v[j]));
      distinct = distinct && d >= separation;
    }
    if (distinct) starts.push_back(u);
  }
  return starts;
}

double nlopt_objective(unsigned n, const double* x, double*, void* data) {
  return static_cast<Search*>(data)->score(std::vector<double>(x, x + n));
}

void run_stage(Search& s, nlopt::algorithm algorithm, const std::string& name, int evaluations,
               const std::vector<double>& start) {
  const std::size_t n = start.size();
  nlopt::opt opt(algorithm, static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_min_objective(&nlopt_objective, &s);
  opt.set_maxeval(evaluations);
  nlopt::srand(1);  // CRS2 and ISRES draw random points: the same fit every time
  if (algorithm == nlopt::LN_BOBYQA) {
    opt.set_xtol_abs(1e-4);  // the Levenberg-Marquardt refinement converges the rest
    opt.set_initial_step(0.05);
  }
  s.stage = name;
  s.run_best = std::numeric_limits<double>::infinity();
  s.run_best_u = start;
  s.run_best_evaluation.reset();
  std::vector<double> x = start;
  double f = 0;
  try {
    opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
    // Converged as far as the objective's resolution allows; the best point is kept.
  } catch (const nlopt::forced_stop&) {
  }
}

/// Scores a design's candidates in parallel batches (every candidate's speeds at once).
void score_design(Search& s, const std::vector<std::vector<double>>& design) {
  constexpr std::size_t batch = 16;  // progress between batches
  for (std::size_t a = 0; a < design.size(); a += batch) {
    const std::vector<std::vector<double>> part(design.begin() + static_cast<std::ptrdiff_t>(a),
                                                design.begin() + static_cast<std::ptrdiff_t>(std::min(design.size(), a + batch)));
    const auto e = s.evaluator.evaluate(part);
    for (const auto& x : e) {
      if (x.failed) ++s.failed;
      s.record(x.failed ? failed_objective : x.objective.value, x.u);
    }
  }
}

/// The global stage's space-filling design: the first `count` points of the Sobol
/// sequence in [0, 1]^n.
void sobol_stage(Search& s, std::size_t n, int count) {
  boost::random::sobol gen(n);
  s.stage = "global (Sobol design)";
  std::vector<std::vector<double>> design(static_cast<std::size_t>(count), std::vector<double>(n));
  for (auto& u : design)
    for (auto& x : u) x = std::ldexp(static_cast<double>(gen()), -64);
  score_design(s, design);
}

/// The adaptive levels of the global stage (calibration_fit.hpp): at level l a Sobol design
/// of `points` points in a box of half-width spacing / 2^l round each of the `centres`
/// best distinct candidates scored so far (at least the box's width apart), the box moved
/// inside [0, 1]^n where it would cross a bound; all boxes of a level in parallel batches.
/// Returns the candidates scored.
std::size_t zoom_stage(Search& s, std::size_t n, double spacing, int levels, int points, std::size_t centres) {
  std::size_t scored = 0;
  for (int level = 1; level <= levels; ++level) {
    const double w = spacing / std::ldexp(1.0, level);
    const auto around = distinct_starts(s.history, centres, 2 * w);
    s.stage = "global (zoom level " + std::to_string(level) + ", half-width " + config::value_text(w) + ")";
    std::vector<std::vector<double>> design;
    for (const auto& c : around) {
      boost::random::sobol gen(n);
      for (int k = 0; k < points; ++k) {
        std::vector<double> u(n);
        for (std::size_t j = 0; j < n; ++j) {
          const double lo = std::clamp(c[j] - w, 0.0, std::max(0.0, 1.0 - 2 * w));
          u[j] = std::min(1.0, lo + 2 * w * std::ldexp(static_cast<double>(gen()), -64));
        }
        design.push_back(std::move(u));
      }
    }
    score_design(s, design);
    scored += design.size();
  }
  return scored;
}

/// Central (one-sided at a bound) differences of the residual vector, one batch.
Eigen::MatrixXd jacobian(CalibrationEvaluator& ev, const std::vector<double>& u, const Evaluation& at, double h,
                         std::size_t& failed) {
  const std::size_t n = u.size(), m = at.objective.residuals.size();
  std::vector<std::vector<double>> batch;
  std::vector<double> lo(n), hi(n);
  for (std::size_t j = 0; j < n; ++j) {
    lo[j] = std::max(0.0, u[j] - h);
    hi[j] = std::min(1.0, u[j] + h);
    auto a = u, b = u;
    a[j] = lo[j];
    b[j] = hi[j];
    batch.push_back(a);
    batch.push_back(b);
  }
  const auto e = ev.evaluate(batch);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(n));
  for (std::size_t j = 0; j < n; ++j) {
    const Evaluation& a = e[2 * j];
    const Evaluation& b = e[2 * j + 1];
    if (a.failed || b.failed || a.objective.residuals.size() != m || b.objective.residuals.size() != m) {
      failed += 1;
      J.col(static_cast<Eigen::Index>(j)).setConstant(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    for (std::size_t i = 0; i < m; ++i)
      J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          (b.objective.residuals[i] - a.objective.residuals[i]) / (hi[j] - lo[j]);
  }
  return J;
}

/// Levenberg-Marquardt on the residual vector from `at` (F is a sum of squares, so a
/// Gauss-Newton model converges where BOBYQA's quadratic model of F stalls on a small,
/// slightly rough objective). Each Jacobian is one parallel batch. On return `J` is the
/// Jacobian at `at`.
void refine(CalibrationEvaluator& ev, Search& s, Evaluation& at, Eigen::MatrixXd& J, double h, std::size_t& failed,
            int iterations) {
  double lambda = 1e-3;
  J = jacobian(ev, at.u, at, h, failed);
  for (int it = 0; it < iterations && J.allFinite(); ++it) {
    const Eigen::Map<const Eigen::VectorXd> r(at.objective.residuals.data(),
                                              static_cast<Eigen::Index>(at.objective.residuals.size()));
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool accepted = false;
    for (int attempt = 0; attempt < 4 && !accepted; ++attempt, lambda *= 10) {
      Eigen::MatrixXd D = A;
      for (Eigen::Index k = 0; k < A.rows(); ++k) D(k, k) += lambda * A(k, k) + 1e-12;
      const Eigen::VectorXd step = D.ldlt().solve(-g);
      std::vector<double> u = at.u;
      double moved = 0;
      for (std::size_t j = 0; j < u.size(); ++j) {
        const double v = std::clamp(u[j] + step(static_cast<Eigen::Index>(j)), 0.0, 1.0);
        moved = std::max(moved, std::abs(v - u[j]));
        u[j] = v;
      }
      if (moved < 1e-9) return;
      Evaluation e = std::move(ev.evaluate({u})[0]);
      if (e.failed) {
        ++failed;
        continue;
      }
      s.record(e.objective.value, u);
      if (e.objective.value < at.objective.value) {
        const double gain = 1 - e.objective.value / at.objective.value;
        at = std::move(e);
        accepted = true;
        lambda = std::max(1e-6, lambda / 30);  // undo the loop's *10 and relax
        J = jacobian(ev, at.u, at, h, failed);
        if (gain < 1e-4) return;
      }
    }
    if (!accepted) return;
  }
}

/// Lag-1 autocorrelation of the residuals within each group (not across groups).
double lag1_correlation(const compare::ObjectiveValue& v) {
  double num = 0, den = 0;
  for (std::size_t g = 0; g < v.groups.size(); ++g) {
    const std::size_t a = v.groups[g].first_residual;
    const std::size_t b = g + 1 < v.groups.size() ? v.groups[g + 1].first_residual : v.residuals.size();
    for (std::size_t i = a; i < b; ++i) {
      den += v.residuals[i] * v.residuals[i];
      if (i + 1 < b) num += v.residuals[i] * v.residuals[i + 1];
    }
  }
  return den > 0 ? num / den : 0;
}

void uncertainty(FitResult& r, const std::vector<CalibrationParameter>& params, const std::vector<double>& u,
                 const Eigen::MatrixXd& J, const Evaluation& at) {
  const std::size_t n = params.size();
  const double groups = static_cast<double>(at.objective.groups.size());
  double max_s = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const auto col = J.col(static_cast<Eigen::Index>(j));
    r.parameters[j].sensitivity_db = col.allFinite() ? col.norm() / std::sqrt(groups) : 0.0;
    max_s = std::max(max_s, r.parameters[j].sensitivity_db);
  }
  std::vector<Eigen::Index> keep;
  for (std::size_t j = 0; j < n; ++j) {
    auto& p = r.parameters[j];
    if (!J.col(static_cast<Eigen::Index>(j)).allFinite()) {
      p.identifiable = false;
      p.kept_initial = true;
      p.note = "the simulation failed next to the optimum";
    } else if (p.sensitivity_db < 1e-3 || p.sensitivity_db < 1e-3 * max_s) {
      p.identifiable = false;
      p.kept_initial = true;
      p.note = "near-zero sensitivity: the no-particle runs do not depend on it";
    } else {
      keep.push_back(static_cast<Eigen::Index>(j));
    }
  }
  for (std::size_t j = 0; j < n; ++j)
    if (std::find(keep.begin(), keep.end(), static_cast<Eigen::Index>(j)) == keep.end())
      r.parameters[j].std = r.parameters[j].std_u = r.parameters[j].std_profile = r.parameters[j].std_curvature =
          std::numeric_limits<double>::quiet_NaN();
  if (keep.empty()) return;  // nothing the data constrain
  Eigen::MatrixXd Jk(J.rows(), static_cast<Eigen::Index>(keep.size()));
  for (std::size_t k = 0; k < keep.size(); ++k) Jk.col(static_cast<Eigen::Index>(k)) = J.col(keep[k]);
  // Residuals that carry information: a bin floored on both sides is exactly 0 and stays
  // 0 under every parameter change (a zero row of J); counting it would shrink s^2.
  double m = 0, ss = 0;
  for (Eigen::Index i = 0; i < Jk.rows(); ++i) {
    const double x = at.objective.residuals[static_cast<std::size_t>(i)];
    if (x != 0 || Jk.row(i).cwiseAbs().maxCoeff() > 0) {
      m += 1;
      ss += x * x;
    }
  }
  r.residual_variance = ss / std::max(1.0, m - static_cast<double>(keep.size()));
  const double rho = lag1_correlation(at.objective);
  r.inflation = rho > 0 ? (1 + rho) / std::max(1e-6, 1 - rho) : 1.0;
  const Eigen::MatrixXd JtJ = Jk.transpose() * Jk;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(JtJ);
  const Eigen::VectorXd lambda = eig.eigenvalues();
  const double lmax = lambda.size() ? lambda.maxCoeff() : 0;
  Eigen::VectorXd inv = lambda;  // pseudo-inverse: a collinear direction gets infinite variance
  for (Eigen::Index k = 0; k < lambda.size(); ++k)
    inv(k) = lambda(k) > 1e-12 * lmax ? 1 / lambda(k) : std::numeric_limits<double>::infinity();
  r.covariance_u.assign(n, std::vector<double>(n, std::numeric_limits<double>::quiet_NaN()));
  for (std::size_t k = 0; k < keep.size(); ++k)
    for (std::size_t l = 0; l < keep.size(); ++l) {
      double c = 0;  // as the variance below: a collinear direction counts where both take part
      for (Eigen::Index q = 0; q < lambda.size(); ++q) {
        const double vk = eig.eigenvectors()(static_cast<Eigen::Index>(k), q),
                     vl = eig.eigenvectors()(static_cast<Eigen::Index>(l), q);
        if (vk != 0 && vl != 0) c += vk * vl * inv(q);
      }
      r.covariance_u[static_cast<std::size_t>(keep[k])][static_cast<std::size_t>(keep[l])] =
          r.inflation * r.residual_variance * c;
    }
  for (std::size_t k = 0; k < keep.size(); ++k) {
    double var = 0;
    for (Eigen::Index q = 0; q < lambda.size(); ++q) {
      const double v = eig.eigenvectors()(static_cast<Eigen::Index>(k), q);
      if (v != 0) var += v * v * inv(q);
    }
    const std::size_t j = static_cast<std::size_t>(keep[k]);
    auto& p = r.parameters[j];
    p.std_u = std::sqrt(r.inflation * r.residual_variance * var);
    p.std = std::abs(params[j].slope_at(u[j])) * p.std_u;
    p.std_curvature = p.std;
    if (!(p.std_u <= 0.25)) {
      p.identifiable = false;
      p.note = "poorly constrained: the std spans more than a quarter of its bounds (or it trades off against "
               "another parameter)";
    }
  }
  // On a bound the value is the bound's, not the data's: the well lies beyond it, and the
  // std (a one-sided curvature there) says nothing about where. A sensitive parameter only:
  // one without effect keeps its initial value whatever the optimiser did with it.
  constexpr double on_bound_u = 1e-3;
  for (const Eigen::Index jk : keep) {
    const std::size_t j = static_cast<std::size_t>(jk);
    auto& p = r.parameters[j];
    if (u[j] <= on_bound_u) p.at_bound = "lower";
    else if (u[j] >= 1 - on_bound_u) p.at_bound = "upper";
    else continue;
    p.identifiable = false;
    p.note = "on its " + p.at_bound + " bound: the data pull it beyond [" + config::value_text(params[j].lower) +
             ", " + config::value_text(params[j].upper) +
             "]; widen the bounds if such a value is physical, else the model lacks what the data show";
  }
}

/// The std's check by the objective's profile (calibration_fit.hpp): for each parameter
/// with a std, u_j +- 2 std_u,j with the others at their linearised conditional optimum,
/// all 2n candidates in one batch.
void profile_check(CalibrationEvaluator& ev, FitResult& r, const std::vector<CalibrationParameter>& params,
                   const Eigen::MatrixXd& J, const Evaluation& at, double fd_step) {
  const std::size_t n = params.size();
  std::vector<std::size_t> checked;
  std::vector<std::vector<double>> batch;
  std::vector<double> shift;  // the actual move of u_j per candidate (clamped at a bound)
  for (std::size_t j = 0; j < n; ++j) {
    auto& p = r.parameters[j];
    p.std_profile = std::numeric_limits<double>::quiet_NaN();
    if (!std::isfinite(p.std_u) || !(p.std_u > 0) || !J.allFinite()) continue;
    // Conditional optimum of the others for a unit move of u_j: -(J_o^T J_o)^+ J_o^T J_j.
    std::vector<Eigen::Index> others;
    for (std::size_t k = 0; k < n; ++k)
      if (k != j && std::isfinite(r.parameters[k].std_u)) others.push_back(static_cast<Eigen::Index>(k));
    Eigen::VectorXd follow = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
    if (!others.empty()) {
      Eigen::MatrixXd Jo(J.rows(), static_cast<Eigen::Index>(others.size()));
      for (std::size_t k = 0; k < others.size(); ++k) Jo.col(static_cast<Eigen::Index>(k)) = J.col(others[k]);
      const Eigen::VectorXd c = Jo.completeOrthogonalDecomposition().solve(-J.col(static_cast<Eigen::Index>(j)));
      for (std::size_t k = 0; k < others.size(); ++k) follow(others[k]) = c(static_cast<Eigen::Index>(k));
    }
    checked.push_back(j);
    for (const double sign : {-1.0, 1.0}) {
      // Not below the Jacobian's step: the curvature is a chord over +-fd_step, and finer
      // ripple of a rough objective says nothing against it.
      const double want = sign * std::max(2 * p.std_u, fd_step);
      const double uj = std::clamp(at.u[j] + want, 0.0, 1.0);
      const double d = uj - at.u[j];
      std::vector<double> u = at.u;
      u[j] = uj;
      for (std::size_t k = 0; k < n; ++k)
        if (k != j) u[k] = std::clamp(u[k] + d * follow(static_cast<Eigen::Index>(k)), 0.0, 1.0);
      batch.push_back(u);
      shift.push_back(d);
    }
  }
  if (batch.empty()) return;
  const auto e = ev.evaluate(batch);
  const double groups = static_cast<double>(at.objective.groups.size());
  const double unit = r.inflation * r.residual_variance;  // c s^2
  for (std::size_t q = 0; q < checked.size(); ++q) {
    auto& p = r.parameters[checked[q]];
    double worst = 0;  // the larger profile std of the two sides, in u
    for (std::size_t side = 0; side < 2; ++side) {
      const Evaluation& x = e[2 * q + side];
      const double d = std::abs(shift[2 * q + side]);
      if (x.failed || d == 0) continue;
      const double rise = (x.objective.value - at.objective.value) * groups / unit;  // in units of c s^2
      const double su = rise > 0 ? d / std::sqrt(rise) : std::numeric_limits<double>::infinity();
      worst = std::max(worst, su);
      p.profile_step_u = std::max(p.profile_step_u, d);
    }
    if (worst == 0) continue;
    p.std_profile = std::abs(params[checked[q]].slope_at(at.u[checked[q]])) * worst;
    const double ratio = worst / p.std_u;
    p.std_check = ratio >= 1 / 1.5 && ratio <= 1.5 ? "agrees" : "disagrees";
  }
}

/// A std whose own profile agrees but which trades off against a disputed parameter
/// (calibration_fit.hpp): j is disputed through k when sqrt(1 - rho^2 + rho^2 R_k^2) lies
/// outside [1/1.5, 1.5]: no std, and the note names k.
void trade_off_check(FitResult& r, const std::vector<CalibrationParameter>& params) {
  const std::size_t n = r.parameters.size();
  if (r.covariance_u.size() != n) return;
  std::vector<double> implied(n, 1.0);
  std::vector<std::size_t> through(n, n);
  std::vector<double> rho_of(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& pk = r.parameters[k];
    if (pk.std_check != "disagrees" || !(pk.std_u > 0)) continue;
    const double rk = std::isfinite(pk.std_profile) ? pk.std_profile / pk.std_curvature
                                                    : pk.profile_step_u / pk.std_u;  // no rise: at least this
    for (std::size_t j = 0; j < n; ++j) {
      if (j == k || r.parameters[j].std_check != "agrees") continue;
      const double cjk = r.covariance_u[j][k], cjj = r.covariance_u[j][j], ckk = r.covariance_u[k][k];
      if (!std::isfinite(cjk) || !(cjj > 0) || !(ckk > 0)) continue;
      const double rho = cjk / std::sqrt(cjj * ckk);
      const double f = std::sqrt(std::max(0.0, 1 - rho * rho + rho * rho * rk * rk));
      if (std::abs(std::log(f)) > std::abs(std::log(implied[j]))) {
        implied[j] = f;
        through[j] = k;
        rho_of[j] = rho;
      }
    }
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (through[j] == n || (implied[j] >= 1 / 1.5 && implied[j] <= 1.5)) continue;
    auto& p = r.parameters[j];
    p.std_check = "trades-off";
    p.trades_off_with = params[through[j]].key;
    char why[480];
    std::snprintf(why, sizeof why,
                  "no std: it trades off against %s (correlation %.2f), whose std the profile disputes; with that "
                  "parameter's spread as its profile gives it, this std would be %.3g times the curvature's (outside "
                  "a factor 1.5), so the curvature's std (%s) does not say where the value may lie",
                  params[through[j]].key.c_str(), rho_of[j], implied[j], config::value_text(p.std_curvature).c_str());
    p.identifiable = false;
    p.std = std::numeric_limits<double>::quiet_NaN();
    p.note = p.note.empty() ? std::string(why) : p.note + "; " + why;
  }
}

/// A simulated session as a perfect model's measurement would be on average: each group's
/// PSD (through the sensor's response, as the objective sees a simulation) plus the
/// measurement's noise PSD N_g, its mean square plus N_g fs / 2; `noise` gets N_g keyed
/// by this session's run labels, for the objective's noise model.
compare::SessionAnalysis as_measured(const Evaluation& e, const compare::NoiseFloor& floor,
                                     const compare::ObjectiveOptions& o,
                                     std::map<std::pair<std::string, std::string>, double>& noise) {
  compare::SessionAnalysis m = e.simulated;
  for (const auto& g : e.objective.groups) {
    const compare::NoiseFloorGroup* fg = floor.group(g.measured_run, g.axis);
    for (auto& run : m.runs) {
      if (run.run.label != g.simulated_run) continue;
      const std::size_t x = compare::axis_index(run, g.axis);
      if (x >= run.axes.size() || x >= run.psd.value.size()) continue;
      const double n = fg ? fg->noise_psd : 0.0;
      double seen = 0, all = 0;
      for (std::size_t k = 0; k < run.psd.value[x].size(); ++k) {
        double& v = run.psd.value[x][k];
        all += v;
        if (!o.sensor_response.empty() && o.sensor_response.has_axis(g.axis))
          v *= o.sensor_response.power_gain(g.axis, run.psd.frequency_hz[k]);
        seen += v;
        v += n;
      }
      double rms = run.axes[x].stats.rms;
      if (all > 0 && !o.sensor_response.empty()) rms *= std::sqrt(seen / all);
      run.axes[x].stats.rms = std::sqrt(rms * rms + n * run.psd.sample_rate_hz / 2);
      noise[{run.run.label, g.axis}] = n;
    }
  }
  return m;
}

/// The optimum's reruns and, when they show a chaotic objective, the model's own scatter
/// (calibration_fit.hpp).
Repeatability repeatability(CalibrationEvaluator& ev, const Evaluation& at, const compare::NoiseFloor& floor,
                            int reruns, std::size_t& failed) {
  Repeatability q;
  std::vector<Evaluation> runs = ev.evaluate_reruns(at.u, reruns);
  std::vector<const Evaluation*> all = {&at};
  for (const auto& e : runs) {
    if (e.failed) {
      ++failed;
      continue;
    }
    q.objectives.push_back(e.objective.value);
    q.spread = std::max(q.spread, std::abs(e.objective.value - at.objective.value));
    all.push_back(&e);
  }
  q.chaotic = q.spread > floor.value;
  if (!q.chaotic || all.size() < 2) return q;
  for (const double f : q.objectives) q.repeat_mean += f / static_cast<double>(q.objectives.size());
  // D: each realisation as the measurement, every other scored against it.
  double sum = 0;
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    compare::ObjectiveOptions o = ev.problem().objective;
    o.noise_psd.clear();
    const compare::SessionAnalysis m = as_measured(*all[i], floor, o, o.noise_psd);
    for (std::size_t j = 0; j < all.size(); ++j) {
      if (j == i) continue;
      sum += compare::calibration_objective(m, all[j]->simulated, o).value;
      ++pairs;
    }
  }
  q.model_scatter = sum / static_cast<double>(pairs);
  q.floor_with_scatter = floor.value + q.model_scatter;
  q.ratio = q.repeat_mean / q.floor_with_scatter;
  return q;
}

}  // namespace

FitResult fit_parameters(CalibrationEvaluator& ev, const FitOptions& o, const FitProgress& progress,
                         const compare::NoiseFloor* floor) {
  const auto& params = ev.problem().parameters;
  const std::size_t n = params.size();
  FitResult r;
  r.parameters.resize(n);
  std::vector<double> u0(n);
  for (std::size_t j = 0; j < n; ++j) u0[j] = params[j].u_of(params[j].initial);
  r.initial = std::move(ev.evaluate({u0})[0]);
  if (r.initial.failed) throw config::ConfigError("the case at its initial values: " + r.initial.error);

  Search s{ev, progress, "initial", u0, r.initial.objective.value, 0, {}, {}, std::numeric_limits<double>::infinity(), {}};
  s.history.emplace_back(r.initial.objective.value, u0);
  int design = 1;  // Sobol: a power of two of at least 16 n points (balanced in every coordinate)
  while (design < static_cast<int>(16 * n)) design *= 2;
  const int global = o.global_evaluations != 0 ? o.global_evaluations
                     : o.global_algorithm == "sobol" ? design
                                                     : static_cast<int>(15 * (n + 1));
  const int local = o.local_evaluations == 0 ? static_cast<int>(15 * (n + 1)) : o.local_evaluations;
  if (global > 0) {
    r.design_points = static_cast<std::size_t>(global);
    if (o.global_algorithm == "sobol") {
      sobol_stage(s, n, global);
      if (o.zoom_levels > 0 && o.zoom_points > 0) {
        const double spacing = std::pow(static_cast<double>(global), -1.0 / static_cast<double>(n));
        const int nstarts = o.starts > 0 ? o.starts : static_cast<int>(3 + n / 3);
        r.zoom_points = zoom_stage(s, n, spacing, o.zoom_levels, o.zoom_points, static_cast<std::size_t>(nstarts));
        r.design_points += r.zoom_points;
      }
    }
    else if (o.global_algorithm == "direct-l") run_stage(s, nlopt::GN_DIRECT_L, "global (DIRECT-L)", global, u0);
    else if (o.global_algorithm == "crs2") run_stage(s, nlopt::GN_CRS2_LM, "global (CRS2)", global, u0);
    else if (o.global_algorithm == "isres") run_stage(s, nlopt::GN_ISRES, "global (ISRES)", global, u0);
    else throw config::ConfigError("global algorithm " + o.global_algorithm + ": expected sobol, direct-l, crs2 or isres");
  }
  // Local stage and refinement from each distinct start; the lowest objective wins.
  const int nstarts = o.starts > 0 ? o.starts : static_cast<int>(3 + n / 3);
  const auto starts = distinct_starts(s.history, static_cast<std::size_t>(nstarts), o.start_separation);
  std::optional<Evaluation> at;
  Eigen::MatrixXd J;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::string tag = starts.size() > 1 ? " " + std::to_string(k + 1) + "/" + std::to_string(starts.size()) : "";
    std::optional<Evaluation> best_here;
    if (local > 0) {
      run_stage(s, nlopt::LN_BOBYQA, "local (BOBYQA)" + tag, local, starts[k]);
      best_here = std::move(s.run_best_evaluation);
    }
    Evaluation here = best_here ? std::move(*best_here) : std::move(ev.evaluate({starts[k]})[0]);
    if (here.failed) {
      ++r.failed;
      continue;
    }
    Eigen::MatrixXd Jk;
    s.stage = "refinement (Levenberg-Marquardt)" + tag;
    refine(ev, s, here, Jk, o.fd_step, r.failed, o.refine_iterations);
    r.local_minima.push_back({here.objective.value, here.u});
    if (!at || here.objective.value < at->objective.value) {
      at = std::move(here);
      J = std::move(Jk);
    }
  }
  r.failed += s.failed;
  if (!at) throw config::ConfigError("the case at every local start failed to simulate");
  const std::vector<double> u = at->u;
  uncertainty(r, params, u, J, *at);
  if (floor) {
    r.has_floor = true;
    r.floor = *floor;
    r.verdict = compare::noise_floor_verdict(at->objective, *floor, ev.problem().objective);
    const double dof = r.verdict.dof_fit;
    const double tolerance = compare::f_quantile_99(dof, dof);
    for (const auto& [f, v] : r.local_minima) r.starts_in_best_basin += f <= at->objective.value * tolerance;
    if (o.reruns > 0) {
      r.repeat = repeatability(ev, *at, *floor, o.reruns, r.failed);
      r.has_repeat = !r.repeat.objectives.empty();
    }
    if (r.has_repeat && r.repeat.chaotic) {
      char why[400];
      std::snprintf(why, sizeof why,
                    "no std: the objective is chaotic at the fitted point (reruns perturbed by 1e-9 relative move it "
                    "by up to %.3g dB^2, more than the noise floor of %.3g), so one trajectory's curvature does not "
                    "say where the value may lie",
                    r.repeat.spread, floor->value);
      for (auto& p : r.parameters) {
        if (p.kept_initial) continue;
        p.std = std::numeric_limits<double>::quiet_NaN();
        p.identifiable = false;
        p.note = p.note.empty() ? std::string(why) : p.note + "; " + why;
      }
    } else if (r.verdict.reaches) {
      profile_check(ev, r, params, J, *at, o.fd_step);
      trade_off_check(r, params);
      for (std::size_t j = 0; j < n; ++j) {
        auto& p = r.parameters[j];
        if (p.std_check != "disagrees") continue;
        char why[400];
        std::snprintf(why, sizeof why,
                      "no std: the profile of the objective disputes the curvature's std (%s against %s, outside a "
                      "factor 1.5): the objective is not the quadratic well the std assumes (a rough or strongly "
                      "nonlinear objective, or a second well near by), so neither says where the value may lie",
                      config::value_text(p.std_profile).c_str(), config::value_text(p.std_curvature).c_str());
        p.identifiable = false;
        p.std = std::numeric_limits<double>::quiet_NaN();
        p.note = p.note.empty() ? std::string(why) : p.note + "; " + why;
      }
    } else {
      char why[320];
      std::snprintf(why, sizeof why,
                    "no std: the fit does not reach the measurement's noise floor (objective %.3g times the floor, "
                    "above %.3g), so the curvature describes a local minimum or a model that cannot represent "
                    "these data",
                    r.verdict.ratio, r.verdict.threshold);
      for (auto& p : r.parameters) {
        if (p.kept_initial) continue;
        p.std = p.std_u = std::numeric_limits<double>::quiet_NaN();
        p.identifiable = false;
        p.note = p.note.empty() ? std::string(why) : p.note + "; " + why;
      }
    }
  }

  for (std::size_t j = 0; j < n && !r.covariance_u.empty(); ++j)
    if (!r.parameters[j].identifiable || !std::isfinite(r.parameters[j].std))
      for (std::size_t k = 0; k < n; ++k)
        r.covariance_u[j][k] = r.covariance_u[k][j] = std::numeric_limits<double>::quiet_NaN();

  std::vector<double> written = u;
  bool reset = false;
  for (std::size_t j = 0; j < n; ++j) {
    r.parameters[j].optimum = params[j].value_at(u[j]);
    const bool keep_initial = r.parameters[j].kept_initial;
    if (keep_initial) {
      written[j] = u0[j];
      reset = true;
    }
    r.parameters[j].fitted = keep_initial ? params[j].initial : r.parameters[j].optimum;
  }
  r.final = reset ? std::move(ev.evaluate({written})[0]) : std::move(*at);
  if (r.final.failed) throw config::ConfigError("the case at the fitted values: " + r.final.error);
  if (floor && reset) r.verdict = compare::noise_floor_verdict(r.final.objective, *floor, ev.problem().objective);
  if (r.has_repeat && r.repeat.chaotic) {
    // Judged by what the model can repeat (calibration_fit.hpp), under the same threshold.
    r.verdict.ratio = r.repeat.ratio;
    r.verdict.reaches = r.repeat.ratio <= r.verdict.threshold;
  }
  r.evaluations = ev.evaluations();
  return r;
}

}  // namespace pdrig::calibrate
