#include "sim/gear/gear_response.hpp"

#include <cmath>
#include <stdexcept>

#include "config/value_text.hpp"
#include "sim/gear/dormand_prince.hpp"

namespace pdrig::sim::gear {

GearResponse simulate_gear_response(const GearPairModel& m, const GearResponseOptions& opt,
                                    const std::function<void(double, double)>& progress) {
  if (!(opt.sample_rate_hz > 0) || !(opt.duration_s > 0) || !(opt.warmup_revolutions >= 0))
    throw std::invalid_argument("gear response: sample rate " + config::value_text(opt.sample_rate_hz) + " Hz, duration " +
                                config::value_text(opt.duration_s) + " s, warm-up " +
                                config::value_text(opt.warmup_revolutions) + " rev: rate and duration must be > 0, warm-up >= 0");
  if (opt.sensor_gear != 1 && opt.sensor_gear != 2)
    throw std::invalid_argument("gear response: sensor gear " + std::to_string(opt.sensor_gear) + ": must be 1 or 2");
  const double fm = m.mesh_frequency_hz();
  DormandPrince dp([&m](double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) { m.rhs(t, y, dy); },
                   {opt.rtol, 1e-15, 0.125 / fm});
  Eigen::VectorXd z = m.static_state(), dz(m.state_size());
  auto advance = [&](double t0, double t1) {
    double a = t0;
    for (double j : m.stiffness_jumps(t0, t1)) {
      dp.advance(a, j, z);
      a = j;
    }
    dp.advance(a, t1, z);
  };
  const double warmup_s = opt.warmup_revolutions * 60.0 / m.params().driver_speed_rpm;
  if (warmup_s > 0) advance(0, warmup_s);

  GearResponse r;
  r.sample_rate_hz = opt.sample_rate_hz;
  const auto n = static_cast<std::size_t>(std::llround(opt.duration_s * opt.sample_rate_hz));
  r.sensors.reserve(n);
  double t = warmup_s;
  for (std::size_t k = 0; k < n; ++k) {
    const double tk = warmup_s + static_cast<double>(k) / opt.sample_rate_hz;
    if (tk > t) advance(t, tk);
    t = tk;
    m.rhs(t, z, dz);
    r.sensors.push(m, opt.sensor_gear, t, z, dz);
    r.mesh_force_n.push_back(m.mesh_force_n(t, z));
    r.transmission_error_m.push_back(m.dynamic_transmission_error_m(t, z));
    if (progress && k % 256 == 0) progress(t - warmup_s, opt.duration_s);
  }
  r.steps = dp.accepted_steps();
  r.rejected = dp.rejected_steps();
  return r;
}

}  // namespace pdrig::sim::gear
