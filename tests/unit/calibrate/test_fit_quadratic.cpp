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
#include <cmath>
#include <cstdio>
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

class Quadratic final : public CalibrationEvaluator {
 public:
  /// kink > 0: u_0's residual term is g(u_0 - u*_0), slope 1 within `kink`, 0.1 beyond.
  Quadratic(std::vector<double> u_star, double noise = eps, double kink = 0)
      : CalibrationEvaluator({parameter("a", 0, 10, 5), parameter("b", 0, 2, 1)}, compare::ObjectiveOptions{}),
        u_star_(std::move(u_star)), noise_(noise), kink_(kink) {}
  std::vector<Evaluation> evaluate(const std::vector<std::vector<double>>& candidates) override {
    std::vector<Evaluation> out;
    for (const auto& u : candidates) {
      ++count_;
      Evaluation e;
      e.u = u;
      compare::ObjectiveGroup g;
      g.measured_run = g.simulated_run = "run";
      g.axis = "x";
      g.bins = m;
      e.objective.groups = {g};
      double ss = 0;
      for (int i = 0; i < m; ++i) {
        double r = noise_ * (i % 2 ? -1 : 1);
        for (int j = 0; j < 2; ++j) {
          double x = u[j] - u_star_[j];
          if (j == 0 && kink_ > 0 && std::abs(x) > kink_) x = std::copysign(kink_ + 0.1 * (std::abs(x) - kink_), x);
          r += a_entry(i, j) * x;
        }
        e.objective.residuals.push_back(r);
        ss += r * r;
      }
      e.objective.value = ss;  // F = r^T r / G, G = 1
      out.push_back(std::move(e));
    }
    return out;
  }

 private:
  std::vector<double> u_star_;
  double noise_, kink_;
};

TEST(CalibrateFit, finds_a_quadratics_minimum_and_its_closed_form_std) {
  Quadratic q({0.3, 0.6});
  const FitResult r = fit_parameters(q, FitOptions{});
  ASSERT_EQ(r.parameters.size(), 2u);
  EXPECT_NEAR(r.parameters[0].optimum, 3.0, 10 * 1e-9);   // LO + u* (HI - LO)
  EXPECT_NEAR(r.parameters[1].optimum, 1.2, 2 * 1e-9);
  EXPECT_NEAR(r.final.objective.value, m * eps * eps, 1e-12);
  // A^T A and its inverse (2 x 2, written out).
  double s00 = 0, s01 = 0, s11 = 0;
  for (int i = 0; i < m; ++i) {
    s00 += a_entry(i, 0) * a_entry(i, 0);
    s01 += a_entry(i, 0) * a_entry(i, 1);
    s11 += a_entry(i, 1) * a_entry(i, 1);
  }
  const double det = s00 * s11 - s01 * s01;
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
  Quadratic q({0.3, 1.3});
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
  Quadratic q({0.3, 0.6}, noise, 0.03);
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

}  // namespace
}  // namespace pdrig::calibrate
