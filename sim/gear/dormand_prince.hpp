#pragma once
// Explicit Runge-Kutta 5(4) of Dormand and Prince (1980) with error-per-step control
// (Hairer, Norsett & Wanner, Solving ODEs I, sec. II.4-5: FSAL, 5th-order solution,
// step factor 0.9 (1/err)^(1/5) limited to [0.2, 5]). Used for the gear-pair model,
// whose right-hand side has kinks (backlash) and jumps at known times (mesh stiffness
// switches): callers integrate piecewise between the jump times and the step control
// resolves the kinks, which is the "step control" treatment of the nonlinearity.

#include <Eigen/Dense>
#include <cstddef>
#include <functional>
#include <limits>

namespace pdrig::sim::gear {

class DormandPrince {
 public:
  using Rhs = std::function<void(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dydt)>;
  struct Options {
    double rtol = 1e-8;
    double atol = 1e-12;
    double h_max = std::numeric_limits<double>::infinity();
  };

  DormandPrince(Rhs rhs, Options options) : rhs_(std::move(rhs)), opt_(options) {}

  /// Advances y from t0 to exactly t1 (> t0). Keeps the last accepted step size for
  /// the next call. Throws std::runtime_error if the step falls below 1e-14 (t1 - t0).
  void advance(double t0, double t1, Eigen::VectorXd& y);

  std::size_t accepted_steps() const { return accepted_; }
  std::size_t rejected_steps() const { return rejected_; }

 private:
  Rhs rhs_;
  Options opt_;
  double h_ = 0;
  std::size_t accepted_ = 0, rejected_ = 0;
  Eigen::VectorXd k1_, k2_, k3_, k4_, k5_, k6_, k7_, tmp_, y5_, err_;
};

}  // namespace pdrig::sim::gear
