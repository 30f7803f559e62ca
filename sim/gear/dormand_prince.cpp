#include "sim/gear/dormand_prince.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pdrig::sim::gear {

void DormandPrince::advance(double t0, double t1, Eigen::VectorXd& y) {
  // Butcher tableau (Dormand & Prince 1980, RK5(4)7M).
  constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  constexpr double a21 = 1.0 / 5;
  constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
  constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                   a65 = -5103.0 / 18656;
  constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
  constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                   e6 = 22.0 / 525, e7 = -1.0 / 40;

  const auto n = y.size();
  for (auto* v : {&k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_, &tmp_, &y5_, &err_})
    if (v->size() != n) v->resize(n);
  const double span = t1 - t0;
  if (!(span > 0)) return;
  double h = h_ > 0 ? std::min(h_, span) : std::min(span, opt_.h_max) * 0.01;
  h = std::min(h, opt_.h_max);
  double t = t0;
  rhs_(t, y, k1_);  // restart after a possible jump at t0: no FSAL across calls
  while (t < t1) {
    bool last = false;
    if (t + h >= t1 || t + h * 1.0000001 >= t1) {
      h = t1 - t;
      last = true;
    }
    tmp_ = y + h * a21 * k1_;
    rhs_(t + c2 * h, tmp_, k2_);
    tmp_ = y + h * (a31 * k1_ + a32 * k2_);
    rhs_(t + c3 * h, tmp_, k3_);
    tmp_ = y + h * (a41 * k1_ + a42 * k2_ + a43 * k3_);
    rhs_(t + c4 * h, tmp_, k4_);
    tmp_ = y + h * (a51 * k1_ + a52 * k2_ + a53 * k3_ + a54 * k4_);
    rhs_(t + c5 * h, tmp_, k5_);
    tmp_ = y + h * (a61 * k1_ + a62 * k2_ + a63 * k3_ + a64 * k4_ + a65 * k5_);
    rhs_(t + h, tmp_, k6_);
    y5_ = y + h * (b1 * k1_ + b3 * k3_ + b4 * k4_ + b5 * k5_ + b6 * k6_);
    rhs_(t + h, y5_, k7_);
    err_ = h * (e1 * k1_ + e3 * k3_ + e4 * k4_ + e5 * k5_ + e6 * k6_ + e7 * k7_);
    double e = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double sc = opt_.atol + opt_.rtol * std::max(std::abs(y[i]), std::abs(y5_[i]));
      e = std::max(e, std::abs(err_[i]) / sc);
    }
    if (e <= 1.0) {
      t = last ? t1 : t + h;
      y = y5_;
      k1_ = k7_;  // FSAL
      ++accepted_;
      const double grow = e == 0 ? 5.0 : std::clamp(0.9 * std::pow(e, -0.2), 0.2, 5.0);
      if (!last) h_ = std::min(h * grow, opt_.h_max);
      h = h_ > 0 ? h_ : h * grow;
    } else {
      ++rejected_;
      h *= std::clamp(0.9 * std::pow(e, -0.2), 0.2, 1.0);
      if (h < 1e-14 * span) throw std::runtime_error("Dormand-Prince: step size underflow");
    }
  }
}

}  // namespace pdrig::sim::gear
