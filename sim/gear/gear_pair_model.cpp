#include "sim/gear/gear_pair_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pdrig::sim::gear {

GearPairModel::GearPairModel(GearPairParams p) : p_(std::move(p)) {
  p_.geometry.validate();
  rb1_ = p_.geometry.base_radius_m(1);
  rb2_ = p_.geometry.base_radius_m(2);
  for (const GearBody* b : {&p_.driver, &p_.driven}) {
    if (!(b->mass_kg > 0) || !(b->inertia_kg_m2 > 0))
      throw std::invalid_argument("gear mass and inertia must be > 0");
    if (!b->rigid_bearings && !(b->bearing_stiffness_n_per_m > 0))
      throw std::invalid_argument("bearing stiffness must be > 0 unless bearings are rigid");
  }
  if (p_.backlash_half_m < 0) throw std::invalid_argument("backlash must be >= 0");
}

double GearPairModel::equivalent_mass_kg() const {
  const double i1 = p_.driver.inertia_kg_m2, i2 = p_.driven.inertia_kg_m2;
  return i1 * i2 / (i1 * rb2_ * rb2_ + i2 * rb1_ * rb1_);
}

double GearPairModel::dynamic_transmission_error_m(double t, const Eigen::VectorXd& z) const {
  return rb1_ * z[th1] - rb2_ * z[th2] + z[y1] - z[y2] -
         transmission_error_m(p_.transmission_error, mesh_frequency_hz(), t);
}

double GearPairModel::mesh_force_n(double t, const Eigen::VectorXd& z) const {
  const double fm = mesh_frequency_hz();
  const double phase = fm > 0 ? t * fm - std::floor(t * fm) : 0.0;
  const double d = dynamic_transmission_error_m(t, z);
  const double dd = rb1_ * z[dof_count + th1] - rb2_ * z[dof_count + th2] + z[dof_count + y1] -
                    z[dof_count + y2] - transmission_error_rate_m_per_s(p_.transmission_error, fm, t);
  return p_.stiffness.at_phase(phase) * dead_zone(d, p_.backlash_half_m) + p_.mesh_damping_n_s_per_m * dd;
}

void GearPairModel::rhs(double t, const Eigen::VectorXd& z, Eigen::VectorXd& dz,
                        const Eigen::Vector2d& fext, double text) const {
  if (dz.size() != 2 * dof_count) dz.resize(2 * dof_count);
  const double fm = mesh_frequency_hz();
  const double phase = fm > 0 ? t * fm - std::floor(t * fm) : 0.0;
  const double w = mesh_force_n(t, z);
  const double side = phase < p_.pitch_point_phase ? 1.0 : -1.0;
  const double friction = p_.friction_coefficient * side * w;
  const auto* v = z.data() + dof_count;
  for (int i = 0; i < dof_count; ++i) dz[i] = v[i];

  auto lateral = [&](const GearBody& b, int dof, double force) {
    if (b.rigid_bearings) return 0.0;
    return (force - b.bearing_damping_n_s_per_m * v[dof] - b.bearing_stiffness_n_per_m * z[dof]) / b.mass_kg;
  };
  dz[dof_count + x1] = lateral(p_.driver, x1, -friction + fext[0]);
  dz[dof_count + y1] = lateral(p_.driver, y1, -w + fext[1]);
  dz[dof_count + x2] = lateral(p_.driven, x2, friction);
  dz[dof_count + y2] = lateral(p_.driven, y2, w);
  const double t1 = rb1_ * p_.load_torque_n_m / rb2_ - p_.motor_stiffness_n_m_per_rad * z[th1] -
                    p_.motor_damping_n_m_s_per_rad * v[th1];
  dz[dof_count + th1] = (t1 - rb1_ * w + text) / p_.driver.inertia_kg_m2;
  dz[dof_count + th2] = (rb2_ * w - p_.load_torque_n_m) / p_.driven.inertia_kg_m2;
}

std::vector<double> GearPairModel::stiffness_jumps(double t0, double t1) const {
  std::vector<double> out;
  const double fm = mesh_frequency_hz();
  const double s = p_.stiffness.switch_phase();
  if (!(fm > 0) || s <= 0 || p_.stiffness.single_n_per_m() == p_.stiffness.double_n_per_m()) return out;
  for (double k = std::floor(t0 * fm); k / fm < t1; k += 1.0)
    for (double ph : {0.0, s}) {
      const double t = (k + ph) / fm;
      if (t > t0 && t < t1) out.push_back(t);
    }
  // Pitch-point friction switch is a jump of the right-hand side too.
  if (p_.friction_coefficient != 0)
    for (double k = std::floor(t0 * fm); k / fm < t1; k += 1.0) {
      const double t = (k + p_.pitch_point_phase) / fm;
      if (t > t0 && t < t1) out.push_back(t);
    }
  std::sort(out.begin(), out.end());
  return out;
}

Eigen::VectorXd GearPairModel::static_state() const {
  // Static mesh force W0 = T_L / r_b2 shared by the mesh (k_mean) and the bearings.
  Eigen::VectorXd z = Eigen::VectorXd::Zero(2 * dof_count);
  const double w0 = p_.load_torque_n_m / rb2_;
  if (w0 == 0) return z;
  const double kb1 = p_.driver.rigid_bearings ? 0 : p_.driver.bearing_stiffness_n_per_m;
  const double kb2 = p_.driven.rigid_bearings ? 0 : p_.driven.bearing_stiffness_n_per_m;
  z[y1] = kb1 > 0 ? -w0 / kb1 : 0;
  z[y2] = kb2 > 0 ? w0 / kb2 : 0;
  // delta needed: W0 = k_mean (delta - b)  ->  put it on the driven gear's twist.
  const double delta = w0 / p_.stiffness.mean_n_per_m() + p_.backlash_half_m;
  z[th2] = -(delta - z[y1] + z[y2]) / rb2_;
  if (p_.motor_stiffness_n_m_per_rad > 0) z[th1] = 0;
  return z;
}

}  // namespace pdrig::sim::gear
