// calibrate::fit_parameters on an objective known in closed form (no simulation): linear
// residuals r(u) = A (u - u*) + e in the normalised coordinates u of two linear-scale
// parameters, one group, so F = r^T r is a quadratic with its minimum at u* and Hessian
// 2 A^T A (docs/calibrate.md, "Uncertainty and identifiability"). A has rows in equal
// pairs and e alternates in sign (e_i = eps (-1)^i), so e is orthogonal to A's columns
// (the minimum of F is u* exactly, with F = e^T e) and its lag-1 autocorrelation is
// negative, so the inflation c is 1. Then, closed forms:
//   sensitivity S_j = |A_j| (column norm; G = 1 group)
//   s^2 = e^T e / (m - n),  Cov_u = s^2 (A^T A)^-1,  std_j = (HI_j - LO_j) sqrt(Cov_u,jj)
// (the Gauss-Newton covariance of a least-squares fit, e.g. Seber and Wild, Nonlinear
// Regression, 1989, section 2.1). The Levenberg-Marquardt step is exact for linear
// residuals and the central-difference Jacobian exact for a linear function up to rounding
// (1e-16 / 0.01 per entry), so u* is found to 1e-9 and the std to 1e-9 relative.
// A minimum beyond a bound (u*_1 = 1.3) ends on it: at_bound "upper", not identifiable,
// the bound's value written. The covariance in u is s^2 (A^T A)^-1 entry by entry.
// A residual with a kink (slope 1 within 0.03 of the optimum in u_0, 0.1 beyond) has the
// curvature's std of the steep part but a profile that rises far less at 2 std: the fit,
// which reaches its noise floor, must report that parameter not identifiable, with no std.
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "calibrate/calibration_fit.hpp"

namespace pdrig::calibrate {
namespace {

constexpr int m = 40;  // residuals
constexpr double eps = 0.01;

double a_entry(int i, int j) {
  const int k = i / 2;  // rows in equal pairs
  return j == 0 ? 1.0 : k / 20.0 - 0.5;
}

CalibrationParameter parameter(const std::string& key, double lower, double upper, double initial) {
  CalibrationParameter p;
  p.key = key;
  p.lower = lower;
  p.upper = upper;
  p.initial = initial;
  p.initial_u = p.u_of(initial);
  return p;
}

/// Any residual vector r(u) in closed form, one group (F = r^T r).
class Residuals final : public CalibrationEvaluator {
 public:
  Residuals(std::vector<CalibrationParameter> params, std::function<std::vector<double>(const std::vector<double>&)> r)
      : CalibrationEvaluator(std::move(params), compare::ObjectiveOptions{}), r_(std::move(r)) {}
  std::vector<Evaluation> evaluate(const std::vector<std::vector<double>>& candidates) override {
    std::vector<Evaluation> out;
    for (const auto& u : candidates) {
      ++count_;
      Evaluation e;
      e.u = u;
      compare::ObjectiveGroup g;
      g.measured_run = g.simulated_run = "run";
      g.axis = "x";
      e.objective.residuals = r_(u);
      g.bins = e.objective.residuals.size();
      e.objective.groups = {g};
      for (const double x : e.objective.residuals) e.objective.value += x * x;  // F = r^T r / G, G = 1
      out.push_back(std::move(e));
    }
    return out;
  }

 private:
  std::function<std::vector<double>(const std::vector<double>&)> r_;
};

/// The quadratic's A^T A: its entries s00, s01, s11 and its determinant.
std::array<double, 4> quadratic_ata() {
  double s00 = 0, s01 = 0, s11 = 0;
  for (int i = 0; i < m; ++i) {
    s00 += a_entry(i, 0) * a_entry(i, 0);
    s01 += a_entry(i, 0) * a_entry(i, 1);
    s11 += a_entry(i, 1) * a_entry(i, 1);
  }
  return {s00, s01, s11, s00 * s11 - s01 * s01};
}

/// The quadratic's residuals A (u - u*) + e for parameters a in [0, 10] and b in [0, 2];
/// kink > 0: u_0's residual term is g(u_0 - u*_0), slope 1 within `kink`, 0.1 beyond.
Residuals quadratic(std::vector<double> u_star, double noise = eps, double kink = 0) {
  return Residuals({parameter("a", 0, 10, 5), parameter("b", 0, 2, 1)}, [=](const std::vector<double>& u) {
    std::vector<double> r(m);
    for (int i = 0; i < m; ++i) {
      r[i] = noise * (i % 2 ? -1 : 1);
      for (int j = 0; j < 2; ++j) {
        double x = u[j] - u_star[j];
        if (j == 0 && kink > 0 && std::abs(x) > kink) x = std::copysign(kink + 0.1 * (std::abs(x) - kink), x);
        r[i] += a_entry(i, j) * x;
      }
    }
    return r;
  });
}

TEST(CalibrateFit, finds_a_quadratics_minimum_and_its_closed_form_std) {
  Residuals q = quadratic({0.3, 0.6});
  const FitResult r = fit_parameters(q, FitOptions{});
  ASSERT_EQ(r.parameters.size(), 2u);
  EXPECT_NEAR(r.parameters[0].optimum, 3.0, 10 * 1e-9);   // LO + u* (HI - LO)
  EXPECT_NEAR(r.parameters[1].optimum, 1.2, 2 * 1e-9);
  EXPECT_NEAR(r.final.objective.value, m * eps * eps, 1e-12);
  // A^T A and its inverse (2 x 2, written out).
  const auto [s00, s01, s11, det] = quadratic_ata();
  const double s2 = m * eps * eps / (m - 2);
  EXPECT_NEAR(r.inflation, 1.0, 0.0);
  EXPECT_NEAR(r.residual_variance, s2, 1e-12 * s2);
  const double std0 = 10 * std::sqrt(s2 * s11 / det), std1 = 2 * std::sqrt(s2 * s00 / det);
  EXPECT_NEAR(r.parameters[0].std, std0, 1e-9 * std0);
  EXPECT_NEAR(r.parameters[1].std, std1, 1e-9 * std1);
  EXPECT_NEAR(r.parameters[0].sensitivity_db, std::sqrt(s00), 1e-9 * std::sqrt(s00));
  ASSERT_EQ(r.covariance_u.size(), 2u);
  EXPECT_NEAR(r.covariance_u[0][0], s2 * s11 / det, 1e-9 * s2 * s11 / det);
  EXPECT_NEAR(r.covariance_u[1][1], s2 * s00 / det, 1e-9 * s2 * s00 / det);
  EXPECT_NEAR(r.covariance_u[0][1], -s2 * s01 / det, 1e-9 * std::abs(s2 * s01 / det));
  EXPECT_EQ(r.covariance_u[0][1], r.covariance_u[1][0]);
  EXPECT_NEAR(r.parameters[1].sensitivity_db, std::sqrt(s11), 1e-9 * std::sqrt(s11));
  for (const auto& p : r.parameters) {
    EXPECT_TRUE(p.identifiable) << p.note;
    EXPECT_EQ(p.at_bound, "");
  }
}

TEST(CalibrateFit, a_minimum_beyond_a_bound_ends_on_it_flagged_at_bound) {
  Residuals q = quadratic({0.3, 1.3});
  const FitResult r = fit_parameters(q, FitOptions{});
  ASSERT_EQ(r.parameters.size(), 2u);
  EXPECT_EQ(r.parameters[1].at_bound, "upper");
  EXPECT_FALSE(r.parameters[1].identifiable);
  EXPECT_NEAR(r.parameters[1].fitted, 2.0, 2 * 1e-3);  // within 1e-3 of the range of the bound
  EXPECT_NE(r.parameters[1].note.find("upper bound"), std::string::npos) << r.parameters[1].note;
  EXPECT_EQ(r.parameters[0].at_bound, "");
}

// eps = 0.3: s^2 = 40 x 0.09 / 38, std_u,0 about sqrt(s^2 / 40) = 0.049, so the profile's
// points lie at 2 std = 0.097 from the optimum, beyond the kink at 0.03 (the Jacobian's
// central differences, +-0.01, lie within it): there the residual term is 0.037, not
// 0.097, the rise about 0.57 instead of 4, and the profile's std 2.6 times the curvature's.
// A noise floor equal to the optimum's objective with many degrees of freedom: the verdict
// is "reaches", so the std is checked (and, before, was reported with "disagrees").
TEST(CalibrateFit, a_std_the_profile_disputes_is_not_reported_and_the_parameter_not_identifiable) {
  constexpr double noise = 0.3;
  Residuals q = quadratic({0.3, 0.6}, noise, 0.03);
  compare::NoiseFloor floor;
  floor.value = m * noise * noise;  // F at the optimum (e is orthogonal to A's columns)
  floor.dof = 1e6;
  const FitResult r = fit_parameters(q, FitOptions{}, {}, &floor);
  ASSERT_TRUE(r.verdict.reaches) << r.verdict.ratio << " above " << r.verdict.threshold;
  EXPECT_NEAR(r.parameters[0].optimum, 3.0, 1e-6);
  const ParameterFit& a = r.parameters[0];
  std::printf("u_0: curvature's std %.4g, profile's %.4g (ratio %.2f)\n", a.std_curvature, a.std_profile,
              a.std_profile / a.std_curvature);
  EXPECT_EQ(a.std_check, "disagrees");
  EXPECT_GT(a.std_profile / a.std_curvature, 1.5);
  EXPECT_FALSE(a.identifiable);
  EXPECT_TRUE(std::isnan(a.std)) << a.std;
  EXPECT_NE(a.note.find("profile of the objective disputes"), std::string::npos) << a.note;
  EXPECT_TRUE(std::isnan(r.covariance_u[0][0]));
  EXPECT_TRUE(std::isnan(r.covariance_u[0][1]));
  // The other parameter's std is checked and stands.
  EXPECT_EQ(r.parameters[1].std_check, "agrees");
  EXPECT_TRUE(r.parameters[1].identifiable) << r.parameters[1].note;
  EXPECT_TRUE(std::isfinite(r.parameters[1].std));
  EXPECT_TRUE(std::isfinite(r.covariance_u[1][1]));
}

FitOptions at_the_start_only() {
  FitOptions o;
  o.global_evaluations = -1;  // the fit starts at u* (the initial values): no search, only
  o.local_evaluations = -1;   // the refinement's Jacobian and the checks after it
  return o;
}

// The profile's probe is max(2 std_u, fd_step) from the optimum, not 2 std_u alone: the
// curvature is a chord over +-fd_step (h = 0.01 in u) and claims nothing finer. Residuals of
// the quadratic's A (two parameters, starting at u* = (0.5, 0.5)) with u_0's term
// g(x) = x + a sin(2 pi x / p), a ripple of period p = h / 2: the central differences at
// +-h see g(+-h) = +-h exactly (h a whole number of periods), so J = A and the std is the
// closed form's. eps is chosen so that std_u,0 = 7 p / 8 = 0.004375 (< h / 2) and the
// ripple's amplitude a = std_u,0: at 2 std_u,0 = 1.75 p the ripple is at its trough,
// g = 2 std - std = std, so a profile probed there rises about (1/2)^2 of the 4 expected
// and disputes a right std by a factor about 2 (computed below from the residuals); probed
// at h it sees g(h) = h and the rise of the quadratic exactly: it agrees, and the std is
// reported as the closed form gives it.
TEST(CalibrateFit, the_profile_probes_no_finer_than_the_jacobians_step_so_a_fine_ripple_does_not_dispute_a_right_std) {
  const auto [s00, s01, s11, det] = quadratic_ata();
  const double h = 0.01, period = h / 2, std_u0 = 7 * period / 8;
  // std_u,0^2 = s^2 s11 / det with s^2 = m eps^2 / (m - 2).
  const double e = std_u0 / std::sqrt(m / (m - 2.0) * s11 / det);
  const double pi = std::acos(-1.0);
  const auto residuals = [&](const std::vector<double>& u) {
    std::vector<double> r(m);
    const double x0 = u[0] - 0.5, x1 = u[1] - 0.5;
    const double g0 = x0 + std_u0 * std::sin(2 * pi * x0 / period);
    for (int i = 0; i < m; ++i) r[i] = e * (i % 2 ? -1 : 1) + a_entry(i, 0) * g0 + a_entry(i, 1) * x1;
    return r;
  };
  Residuals q({parameter("a", 0, 10, 5), parameter("b", 0, 2, 1)}, residuals);
  compare::NoiseFloor floor;
  floor.value = m * e * e;
  floor.dof = 1e6;
  const FitResult r = fit_parameters(q, at_the_start_only(), {}, &floor);
  ASSERT_TRUE(r.verdict.reaches);
  const double s2 = m * e * e / (m - 2);
  const double std0 = 10 * std::sqrt(s2 * s11 / det);
  const ParameterFit& a = r.parameters[0];
  EXPECT_NEAR(a.std_curvature, std0, 1e-6 * std0);
  // What a probe at 2 std would have seen: u_0 + 2 std_u,0 with u_1 at its linearised
  // conditional optimum, -s01 / s11 per unit of u_0.
  const double d = 2 * std_u0;
  std::vector<double> old_probe = {0.5 + d, 0.5 - d * s01 / s11};
  double f0 = 0, f1 = 0;
  for (const double x : residuals({0.5, 0.5})) f0 += x * x;
  for (const double x : residuals(old_probe)) f1 += x * x;
  const double old_ratio = d / std::sqrt((f1 - f0) / s2) / std_u0;
  std::printf("profile at 2 std: %.3f times the curvature's std; at h: %.6f\n", old_ratio,
              a.std_profile / a.std_curvature);
  EXPECT_GT(old_ratio, 1.5);  // the rule before would have disputed it
  EXPECT_NEAR(a.profile_step_u, h, 1e-15);
  EXPECT_EQ(a.std_check, "agrees");
  EXPECT_NEAR(a.std_profile / a.std_curvature, 1.0, 1e-6);
  EXPECT_TRUE(a.identifiable) << a.note;
  EXPECT_NEAR(a.std, std0, 1e-6 * std0);
}

// A parameter whose own profile agrees is not identifiable when it trades off against one
// whose std the profile disputes. Three parameters, residuals A (u - u*) + e + one extra
// residual q(z): A's columns 1, t_k = k / 20 - 0.5 and 1 + 0.5 (-1)^k (rows in equal pairs,
// e = eps (-1)^i orthogonal to all three), so u_0 and u_2 are strongly correlated under
// Cov_u = s^2 (A^T A)^-1 and u_1 barely; q(z) = H max(0, 1 - |z| / z0) with
// z = (A^T A)_0 . x / (A^T A)_00 (x = u - u*), a hump that the profile paths of u_1 and u_2
// never leave (a profile path of u_j is x along column j of (A^T A)^-1, orthogonal to row 0
// of A^T A for j != 0: z = 0) and the central differences do not see (it is symmetric in
// every x_j), so J = A. u_0's profile path, x = d (A^T A)^-1_0 / (A^T A)^-1_00, has
// z = d / ((A^T A)_00 (A^T A)^-1_00), beyond z0 at the probe, where the hump is gone:
// with H^2 = 3 s^2 its rise is 4 - 3 = 1 (units of s^2; c = 1: the residuals'
// lag-1 correlation is negative), not 4, so its profile std is 2 times the curvature's:
// disputed, R_0 = 2. Then u_2's std, were u_0's spread R_0 times the curvature's, would be
// sqrt(1 - rho_02^2 + rho_02^2 R_0^2) times it (the Gaussian regression of u_2 on u_0):
// 1.84 > 1.5, so u_2 is not identifiable ("trades-off"); u_1's factor is 1.003: it stands.
// s^2 = (m eps^2 + H^2) / (m + 1 - 3) with H^2 = 3 s^2: s^2 = m eps^2 / (m - 5).
TEST(CalibrateFit, a_parameter_that_trades_off_against_a_disputed_one_is_not_identifiable) {
  const auto col = [](int i, int j) {
    const int k = i / 2;
    return j == 0 ? 1.0 : j == 1 ? k / 20.0 - 0.5 : 1 + 0.5 * (k % 2 ? -1 : 1);
  };
  double ata[3][3] = {};
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l) ata[j][l] += col(i, j) * col(i, l);
  // (A^T A)^-1 by cofactors.
  const auto cof = [&](int j, int l) {
    const int j1 = (j + 1) % 3, j2 = (j + 2) % 3, l1 = (l + 1) % 3, l2 = (l + 2) % 3;
    return ata[l1][j1] * ata[l2][j2] - ata[l1][j2] * ata[l2][j1];
  };
  const double det = ata[0][0] * cof(0, 0) + ata[0][1] * cof(1, 0) + ata[0][2] * cof(2, 0);
  double inv[3][3];
  for (int j = 0; j < 3; ++j)
    for (int l = 0; l < 3; ++l) inv[j][l] = cof(j, l) / det;
  const double rho02 = inv[0][2] / std::sqrt(inv[0][0] * inv[2][2]);
  const double rho01 = inv[0][1] / std::sqrt(inv[0][0] * inv[1][1]);
  const double e = 0.2, s2 = m * e * e / (m - 5), hump = std::sqrt(3 * s2), z0 = 0.02;
  const auto residuals = [&](const std::vector<double>& u) {
    std::vector<double> r(m + 1);
    const double x0 = u[0] - 0.5, x1 = u[1] - 0.5, x2 = u[2] - 0.5;
    for (int i = 0; i < m; ++i) r[i] = e * (i % 2 ? -1 : 1) + col(i, 0) * x0 + col(i, 1) * x1 + col(i, 2) * x2;
    r[m] = hump * std::max(0.0, 1 - std::abs((ata[0][0] * x0 + ata[0][1] * x1 + ata[0][2] * x2) / ata[0][0]) / z0);
    return r;
  };
  Residuals q({parameter("a", 0, 1, 0.5), parameter("b", 0, 1, 0.5), parameter("c", 0, 1, 0.5)}, residuals);
  compare::NoiseFloor floor;
  floor.value = m * e * e + 3 * s2;
  floor.dof = 1e6;
  const FitResult r = fit_parameters(q, at_the_start_only(), {}, &floor);
  ASSERT_TRUE(r.verdict.reaches);
  const double std_u0 = std::sqrt(s2 * inv[0][0]);
  ASSERT_GT(2 * std_u0 / (ata[0][0] * inv[0][0]), z0);  // u_0's probe leaves the hump
  EXPECT_NEAR(r.residual_variance, s2, 1e-9 * s2);
  EXPECT_EQ(r.parameters[0].std_check, "disagrees");
  const double r0 = r.parameters[0].std_profile / r.parameters[0].std_curvature;
  EXPECT_NEAR(r0, 2.0, 1e-6);
  const double f2 = std::sqrt(1 - rho02 * rho02 + rho02 * rho02 * 4), f1 = std::sqrt(1 - rho01 * rho01 + rho01 * rho01 * 4);
  std::printf("rho_02 %.3f: factor %.3f; rho_01 %.3f: factor %.4f\n", rho02, f2, rho01, f1);
  ASSERT_GT(f2, 1.5);
  ASSERT_LT(f1, 1.5);
  const ParameterFit& c = r.parameters[2];
  EXPECT_EQ(c.std_check, "trades-off");
  EXPECT_EQ(c.trades_off_with, "a");
  EXPECT_FALSE(c.identifiable);
  EXPECT_TRUE(std::isnan(c.std));
  EXPECT_NE(c.note.find("trades off against a"), std::string::npos) << c.note;
  EXPECT_TRUE(std::isnan(r.covariance_u[2][2]));
  const ParameterFit& b = r.parameters[1];
  EXPECT_EQ(b.std_check, "agrees");
  EXPECT_NEAR(b.std_profile / b.std_curvature, 1.0, 1e-6);
  EXPECT_TRUE(b.identifiable) << b.note;
  EXPECT_NEAR(b.std, std::sqrt(s2 * inv[1][1]), 1e-6 * std::sqrt(s2 * inv[1][1]));
}

}  // namespace
}  // namespace pdrig::calibrate
