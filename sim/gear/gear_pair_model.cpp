#include "sim/gear/gear_pair_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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
                        const Eigen::Vector2d& fext, double text, const Eigen::VectorXd* external_modal_force) const {
  if (dz.size() != state_size()) dz.resize(state_size());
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
  if (flex_) {
    const GearBody& b = p_.driver;
    const Eigen::Vector3d f(
        -friction + fext[0] - b.bearing_damping_n_s_per_m * v[x1] - b.bearing_stiffness_n_per_m * z[x1],
        -w + fext[1] - b.bearing_damping_n_s_per_m * v[y1] - b.bearing_stiffness_n_per_m * z[y1], t1 - rb1_ * w + text);
    flexible_rhs(t, z, dz, w, f, external_modal_force);
  }
}

double GearPairModel::total_angle_rad(double t, const Eigen::VectorXd& z) const {
  return p_.driver_speed_rpm * 2 * M_PI / 60 * t + z[th1];
}

namespace {

// T(theta) = blockdiag(Rot(-theta), 1): inertial (x, y, th) -> gear-fixed.
Eigen::Matrix3d to_gear_fixed(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d m;
  m << c, s, 0, -s, c, 0, 0, 0, 1;
  return m;
}

}  // namespace

void GearPairModel::set_flexible_driver(std::shared_ptr<const FlexibleDriverModes> modes) {
  if (!modes) {
    flex_.reset();
    return;
  }
  const FlexibleDriverModes& f = *modes;
  const Eigen::Index n = f.omega_rad_per_s.size();
  if (n < 1 || f.zeta.size() != n || f.hub_participation.rows() != n || f.hub_participation.cols() != 3 ||
      !f.mesh_modal_force_per_n)
    throw std::invalid_argument("flexible driver: need N >= 1 modes with N damping ratios, an N x 3 hub participation "
                                "and the mesh modal force");
  for (Eigen::Index r = 0; r < n; ++r)
    if (!(f.omega_rad_per_s[r] > 0) || !(f.zeta[r] >= 0))
      throw std::invalid_argument("flexible driver: mode " + std::to_string(r) + " needs omega > 0 and zeta >= 0");
  const Eigen::Matrix3d added = f.hub_participation.transpose() * f.hub_participation;
  Eigen::Matrix3d a = Eigen::Vector3d(p_.driver.mass_kg, p_.driver.mass_kg, p_.driver.inertia_kg_m2).asDiagonal();
  a -= added;
  const bool ok = p_.driver.rigid_bearings ? a(2, 2) > 0 : a.llt().info() == Eigen::Success;
  if (!ok)
    throw std::invalid_argument("flexible driver: the lumped driver's mass " + std::to_string(p_.driver.mass_kg) +
                                " kg and inertia " + std::to_string(p_.driver.inertia_kg_m2) +
                                " kg m^2 must exceed the kept modes' effective mass (" + std::to_string(added(0, 0)) +
                                ", " + std::to_string(added(1, 1)) + " kg) and inertia " + std::to_string(added(2, 2)) +
                                " kg m^2 (M_rr - L^T L must be positive definite)");
  flex_ = std::move(modes);
}

double GearPairModel::driver_energy_j(double t, const Eigen::VectorXd& z) const {
  if (!flex_) return 0;
  const FlexibleDriverModes& f = *flex_;
  const int n = f.count();
  const Eigen::Vector3d v(z[dof_count + x1], z[dof_count + y1], z[dof_count + th1]);
  const auto eta = z.segment(modal_offset(), n), etad = z.segment(modal_velocity_offset(), n);
  const Eigen::Vector3d m(p_.driver.mass_kg, p_.driver.mass_kg, p_.driver.inertia_kg_m2);
  const Eigen::VectorXd li_v = f.hub_participation * (to_gear_fixed(total_angle_rad(t, z)) * v);
  return 0.5 * v.dot(m.cwiseProduct(v)) + li_v.dot(etad) + 0.5 * etad.squaredNorm() +
         0.5 * (f.omega_rad_per_s.array() * eta.array()).matrix().squaredNorm();
}

void GearPairModel::flexible_rhs(double t, const Eigen::VectorXd& z, Eigen::VectorXd& dz, double w,
                                 const Eigen::Vector3d& force, const Eigen::VectorXd* pext) const {
  const FlexibleDriverModes& f = *flex_;
  const int n = f.count(), o = modal_offset(), ov = modal_velocity_offset(), oe = energy_offset();
  const double th = total_angle_rad(t, z), c = std::cos(th), s = std::sin(th);
  const Eigen::Matrix3d tr = to_gear_fixed(th);
  thread_local Eigen::VectorXd p, r;
  thread_local Eigen::Matrix<double, Eigen::Dynamic, 3> li;
  p.resize(n);
  f.mesh_modal_force_per_n(th, p);
  p *= w;
  if (pext) {
    if (pext->size() != n)
      throw std::invalid_argument("flexible driver: external modal force has " + std::to_string(pext->size()) +
                                  " entries, expected " + std::to_string(n));
    p += *pext;
  }
  li.noalias() = f.hub_participation * tr;
  const auto eta = z.segment(o, n), etad = z.segment(ov, n);
  r = p - (2 * f.zeta.array() * f.omega_rad_per_s.array() * etad.array() +
           f.omega_rad_per_s.array().square() * eta.array()).matrix();
  Eigen::Matrix3d a = -li.transpose() * li;
  a.diagonal() += Eigen::Vector3d(p_.driver.mass_kg, p_.driver.mass_kg, p_.driver.inertia_kg_m2);
  const Eigen::Vector3d b = force - li.transpose() * r;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  if (p_.driver.rigid_bearings)
    acc[2] = b[2] / a(2, 2);  // hub held laterally: x1'' = y1'' = 0
  else
    acc = a.llt().solve(b);
  dz.segment(o, n) = etad;
  dz.segment(ov, n) = r - li * acc;
  dz[dof_count + x1] = acc[0];
  dz[dof_count + y1] = acc[1];
  dz[dof_count + th1] = acc[2];
  // Energy flows (top comment).
  const Eigen::Vector3d v(z[dof_count + x1], z[dof_count + y1], z[dof_count + th1]);
  Eigen::Matrix3d dtr;
  dtr << -s, c, 0, -c, -s, 0, 0, 0, 0;
  const double speed = p_.driver_speed_rpm * 2 * M_PI / 60 + v[2];
  dz[oe] = force.dot(v) + p.dot(etad);
  dz[oe + 1] = (2 * f.zeta.array() * f.omega_rad_per_s.array() * etad.array().square()).sum();
  dz[oe + 2] = speed * (f.hub_participation * (dtr * v)).dot(etad);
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
  Eigen::VectorXd z = Eigen::VectorXd::Zero(state_size());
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
  if (flex_) {  // the body statically deflected by the static mesh force at t = 0
    Eigen::VectorXd g(flex_->count());
    flex_->mesh_modal_force_per_n(total_angle_rad(0, z), g);
    z.segment(modal_offset(), flex_->count()) = (w0 * g.array() / flex_->omega_rad_per_s.array().square()).matrix();
  }
  return z;
}

}  // namespace pdrig::sim::gear
