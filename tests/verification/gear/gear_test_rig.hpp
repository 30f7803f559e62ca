#pragma once
// Spur pairs for the gear-dynamics verification cases (a small one, and the paper rig's
// geometry), and a driver that integrates the model over whole excitation periods and
// returns the dynamic transmission error sampled along the way.

#include <cmath>
#include <vector>

#include "sim/gear/dormand_prince.hpp"
#include "sim/gear/gear_pair_model.hpp"

namespace pdrig::sim::gear::test {

/// The paper rig's spur pair (m = 10 mm, 30:90 teeth, 20 deg, 130 mm face): the geometry
/// of the cases that model the full-size gearbox (flexible driver, housing response).
inline GearPairGeometry paper_pair_geometry() {
  GearPairGeometry g;
  g.module_m = 0.01;
  g.driver_teeth = 30;
  g.driven_teeth = 90;
  g.pressure_angle_rad = 20 * M_PI / 180;
  g.face_width_m = 0.13;
  return g;
}

inline GearPairParams torsional_pair(double k_n_per_m) {
  GearPairParams p;
  p.geometry.module_m = 3e-3;
  p.geometry.driver_teeth = 30;
  p.geometry.driven_teeth = 90;
  p.geometry.pressure_angle_rad = 20 * M_PI / 180;
  p.geometry.face_width_m = 0.02;
  p.stiffness = MeshStiffness::constant(k_n_per_m);
  p.driver = {0.6, 6e-4, 0, 0, true};
  p.driven = {5.0, 4.5e-2, 0, 0, true};
  p.driver_speed_rpm = 300;
  return p;
}

/// Integrates from z over `periods` of length `period_s`, jumping the stiffness at the
/// model's jump times; samples delta `per_period` times per period.
inline std::vector<double> run_delta(const GearPairModel& m, Eigen::VectorXd& z, double& t,
                                     double period_s, int periods, int per_period, double rtol = 1e-9) {
  DormandPrince dp([&m](double tt, const Eigen::VectorXd& y, Eigen::VectorXd& dy) { m.rhs(tt, y, dy); },
                   {rtol, 1e-16, period_s / 8});
  std::vector<double> out;
  const double dt = period_s / per_period;
  for (int i = 0; i < periods * per_period; ++i) {
    const double t1 = t + dt;
    double a = t;
    for (double j : m.stiffness_jumps(t, t1)) {
      dp.advance(a, j, z);
      a = j;
    }
    dp.advance(a, t1, z);
    t = t1;
    out.push_back(m.dynamic_transmission_error_m(t, z));
  }
  return out;
}

}  // namespace pdrig::sim::gear::test
