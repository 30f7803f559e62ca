#include "sim/gear/gear_pair_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "config/value_text.hpp"

namespace pdrig::sim::gear {

GearPairModel::GearPairModel(GearPairParams p) : p_(std::move(p)) {
  p_.geometry.validate();
  rb1_ = p_.geometry.base_radius_m(1);
  rb2_ = p_.geometry.base_radius_m(2);
  for (const GearBody* b : {&p_.driver, &p_.driven}) {
    const std::string which = b == &p_.driver ? "driver" : "driven gear";
    if (!(b->mass_kg > 0) || !(b->inertia_kg_m2 > 0))
      throw std::invalid_argument(which + ": mass " + config::value_text(b->mass_kg) + " kg, inertia " +
                                  config::value_text(b->inertia_kg_m2) + " kg m^2: both must be > 0");
    if (!b->rigid_bearings && !(b->bearing_stiffness_n_per_m > 0))
      throw std::invalid_argument(which + ": bearing stiffness " + config::value_text(b->bearing_stiffness_n_per_m) +
                                  " N/m: must be > 0 unless bearings are rigid");
  }
  if (!(p_.backlash_half_m >= 0))
    throw std::invalid_argument("half backlash " + config::value_text(p_.backlash_half_m) + " m: must be >= 0");
  p_.driver_housing.validate("driver housing");
  p_.driven_housing.validate("driven housing");
  if (p_.sensor.housing != 1 && p_.sensor.housing != 2) throw std::invalid_argument("bearing-cap sensor housing " + std::to_string(p_.sensor.housing) + ": must be 1 or 2");
  if (!(p_.sensor.axes * p_.sensor.axes.transpose()).isIdentity(1e-6))
    throw std::invalid_argument("bearing-cap sensor axes must be orthonormal");
  if (!std::isfinite(p_.misalignment_rad) || std::abs(p_.misalignment_rad) > 0.1 || !std::isfinite(p_.load_offset_m))
    throw std::invalid_argument("misalignment " + config::value_text(p_.misalignment_rad) + " rad, load offset " +
                                config::value_text(p_.load_offset_m) + " m: must be finite, misalignment below 0.1 rad");
  const double aw = p_.geometry.working_pressure_angle_rad();
  pitch1_ = p_.geometry.pitch_radius_m(1) * Eigen::Vector2d(std::cos(aw), std::sin(aw));
  pitch2_ = -p_.geometry.pitch_radius_m(2) * Eigen::Vector2d(std::cos(aw), std::sin(aw));
}

double GearPairModel::equivalent_mass_kg() const {
  const double i1 = p_.driver.inertia_kg_m2, i2 = p_.driven.inertia_kg_m2;
  return i1 * i2 / (i1 * rb2_ * rb2_ + i2 * rb1_ * rb1_);
}

double GearPairModel::rigid_transmission_error_m(double t, const Eigen::VectorXd& z) const {
  return rb1_ * z[th1] - rb2_ * z[th2] + z[y1] - z[y2] -
         transmission_error_m(p_.transmission_error, mesh_frequency_hz(), t);
}

namespace {

// The flexible driver's mesh modal force per N at the angle of state z (thread-local buffer).
const Eigen::VectorXd& mesh_modal_force(const FlexibleDriverModes* f, double theta) {
  thread_local Eigen::VectorXd g;
  if (!f) {
    g.resize(0);
    return g;
  }
  g.resize(f->count());
  f->mesh_modal_force_per_n(theta, g);
  return g;
}

}  // namespace

double GearPairModel::dynamic_transmission_error_m(double t, const Eigen::VectorXd& z) const {
  double d = rigid_transmission_error_m(t, z);
  if (flex_) d -= mesh_modal_force(flex_.get(), total_angle_rad(t, z)).dot(z.segment(modal_offset(), flex_->count()));
  return d;
}

double GearPairModel::mesh_force_n(double t, const Eigen::VectorXd& z) const {
  const double theta = total_angle_rad(t, z);
  return mesh_force_with(t, z, mesh_modal_force(flex_.get(), theta), mesh_residual_compliance(theta));
}

double GearPairModel::mesh_residual_compliance(double theta) const {
  return flex_ && flex_->mesh_residual_compliance_m_per_n ? flex_->mesh_residual_compliance_m_per_n(theta) : 0.0;
}

double GearPairModel::mesh_force_with(double t, const Eigen::VectorXd& z, const Eigen::VectorXd& g,
                                      double c_res) const {
  const double fm = mesh_frequency_hz();
  const double phase = fm > 0 ? t * fm - std::floor(t * fm) : 0.0;
  double d = rigid_transmission_error_m(t, z);
  double dd = rb1_ * z[dof_count + th1] - rb2_ * z[dof_count + th2] + z[dof_count + y1] - z[dof_count + y2] -
              transmission_error_rate_m_per_s(p_.transmission_error, fm, t);
  if (g.size()) {  // the rim's elastic displacement along the line of action (top comment)
    d -= g.dot(z.segment(modal_offset(), g.size()));
    dd -= g.dot(z.segment(modal_velocity_offset(), g.size()));
  }
  double k = p_.stiffness.at_phase(phase), c = p_.mesh_damping_n_s_per_m;
  if (c_res > 0) {  // the static correction in series (top comment)
    const double s = 1 / (1 + k * c_res);
    k *= s;
    c *= s * s;
  }
  return k * dead_zone(d, p_.backlash_half_m) + c * dd;
}

Eigen::Vector2d GearPairModel::radial_bearing_force(int gear, const Eigen::VectorXd& z) const {
  const GearBody& b = gear == 1 ? p_.driver : p_.driven;
  if (b.rigid_bearings) return Eigen::Vector2d::Zero();
  const int g = gear == 1 ? x1 : x2, h = gear == 1 ? h1 : h2;
  const double* v = z.data() + dof_count;
  return {b.bearing_stiffness_n_per_m * (z[g] - z[h]) + b.bearing_damping_n_s_per_m * (v[g] - v[h]),
          b.bearing_stiffness_n_per_m * (z[g + 1] - z[h + 1]) + b.bearing_damping_n_s_per_m * (v[g + 1] - v[h + 1])};
}

BearingLoads GearPairModel::bearing_loads_with(const Eigen::VectorXd& z, double w, const Eigen::Vector3d& ext) const {
  BearingLoads l;
  const double fz1 = -w * std::tan(p_.misalignment_rad), fz2 = -fz1;
  const double e = p_.load_offset_m;
  l.force_n[0] << radial_bearing_force(1, z), fz1;
  l.force_n[1] << radial_bearing_force(2, z), fz2;
  l.moment_n_m[0] = Eigen::Vector2d(pitch1_.y() * fz1 + e * w, -pitch1_.x() * fz1);
  l.moment_n_m[1] = Eigen::Vector2d(pitch2_.y() * fz2 - e * w, -pitch2_.x() * fz2);
  const int d = p_.damper_gear == 2 ? 1 : 0;  // the external load's bearing
  l.force_n[d][2] += ext[0];
  l.moment_n_m[d] += ext.tail<2>();
  return l;
}

BearingLoads GearPairModel::bearing_loads(double t, const Eigen::VectorXd& z, const Eigen::Vector3d& ext) const {
  return bearing_loads_with(z, mesh_force_n(t, z), ext);
}

Eigen::Vector3d GearPairModel::bearing_cap_acceleration(const Eigen::VectorXd& dz) const {
  const int h = p_.sensor.housing == 1 ? h1 : h2;
  return p_.sensor.axes * housing_point_acceleration(dz.data() + dof_count + h, p_.sensor.position_m);
}

Eigen::Vector3d GearPairModel::gear_centre_acceleration(int gear, const Eigen::VectorXd& dz) const {
  const int g = gear == 1 ? x1 : x2, h = gear == 1 ? h1 : h2;
  return {dz[dof_count + g], dz[dof_count + g + 1], dz[dof_count + h + 2]};
}

void GearPairModel::rhs(double t, const Eigen::VectorXd& z, Eigen::VectorXd& dz,
                        const Eigen::Vector2d& fext, double text, const Eigen::VectorXd* external_modal_force,
                        const Eigen::Vector3d& axial_tilt) const {
  if (dz.size() != state_size()) dz.resize(state_size());
  const double fm = mesh_frequency_hz();
  const double phase = fm > 0 ? t * fm - std::floor(t * fm) : 0.0;
  const double theta = total_angle_rad(t, z);
  const Eigen::VectorXd& g = mesh_modal_force(flex_.get(), theta);
  const double w = mesh_force_with(t, z, g, mesh_residual_compliance(theta));
  const double side = phase < p_.pitch_point_phase ? 1.0 : -1.0;
  const double friction = p_.friction_coefficient * side * w;
  const auto* v = z.data() + dof_count;
  for (int i = 0; i < dof_count; ++i) dz[i] = v[i];

  const BearingLoads bl = bearing_loads_with(z, w, axial_tilt);
  auto lateral = [&](const GearBody& b, int gear, int axis, double force) {
    if (b.rigid_bearings) return 0.0;
    return (force - bl.force_n[gear - 1][axis]) / b.mass_kg;
  };
  // The external (damper) load on the gear that carries the damper (params().damper_gear).
  const bool on_driven = p_.damper_gear == 2;
  const Eigen::Vector2d f1 = on_driven ? Eigen::Vector2d::Zero() : fext;
  const Eigen::Vector2d f2 = on_driven ? fext : Eigen::Vector2d::Zero();
  const double text1 = on_driven ? 0.0 : text, text2 = on_driven ? text : 0.0;
  dz[dof_count + x1] = lateral(p_.driver, 1, 0, -friction + f1[0]);
  dz[dof_count + y1] = lateral(p_.driver, 1, 1, -w + f1[1]);
  dz[dof_count + x2] = lateral(p_.driven, 2, 0, friction + f2[0]);
  dz[dof_count + y2] = lateral(p_.driven, 2, 1, w + f2[1]);
  const double t1 = rb1_ * p_.load_torque_n_m / rb2_ - p_.motor_stiffness_n_m_per_rad * z[th1] -
                    p_.motor_damping_n_m_s_per_rad * v[th1];
  dz[dof_count + th1] = (t1 - rb1_ * w + text1) / p_.driver.inertia_kg_m2;
  dz[dof_count + th2] = (rb2_ * w - p_.load_torque_n_m + text2) / p_.driven.inertia_kg_m2;
  p_.driver_housing.accelerations(z.data() + h1, v + h1, bl.force_n[0], bl.moment_n_m[0], dz.data() + dof_count + h1);
  p_.driven_housing.accelerations(z.data() + h2, v + h2, bl.force_n[1], bl.moment_n_m[1], dz.data() + dof_count + h2);
  if (flex_) {
    const Eigen::Vector3d f(-friction + f1[0] - bl.force_n[0][0], -w + f1[1] - bl.force_n[0][1],
                            t1 - rb1_ * w + text1);
    flexible_rhs(t, z, dz, w, g, f, external_modal_force);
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
      throw std::invalid_argument("flexible driver: mode " + std::to_string(r) + ": omega " + config::value_text(f.omega_rad_per_s[r]) +
                                  " rad/s, zeta " + config::value_text(f.zeta[r]) + ": needs omega > 0 and zeta >= 0");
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
                                 const Eigen::VectorXd& g, const Eigen::Vector3d& force,
                                 const Eigen::VectorXd* pext) const {
  const FlexibleDriverModes& f = *flex_;
  const int n = f.count(), o = modal_offset(), ov = modal_velocity_offset(), oe = energy_offset();
  const double th = total_angle_rad(t, z), c = std::cos(th), s = std::sin(th);
  const Eigen::Matrix3d tr = to_gear_fixed(th);
  thread_local Eigen::VectorXd p, r;
  thread_local Eigen::Matrix<double, Eigen::Dynamic, 3> li;
  p = w * g;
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
  // Static mesh force W0 = T_L / r_b2 shared by the mesh (k_mean), the bearings and the
  // housings (their springs in series).
  Eigen::VectorXd z = Eigen::VectorXd::Zero(state_size());
  const double w0 = p_.load_torque_n_m / rb2_;
  if (w0 == 0) return z;
  const double kb1 = p_.driver.rigid_bearings ? 0 : p_.driver.bearing_stiffness_n_per_m;
  const double kb2 = p_.driven.rigid_bearings ? 0 : p_.driven.bearing_stiffness_n_per_m;
  const LumpedHousing* hs[2] = {&p_.driver_housing, &p_.driven_housing};
  const int hi[2] = {h1, h2};
  // Housing deflections under the static bearing loads (the flexible body's static
  // deflection does not change them).
  Eigen::VectorXd probe = z;
  const BearingLoads bl = bearing_loads_with(probe, w0, Eigen::Vector3d::Zero());
  for (int i = 0; i < 2; ++i) {
    if (!hs[i]->present) continue;
    const double sign = i == 0 ? -1.0 : 1.0;  // radial: the mesh pushes the driver to -y, the driven to +y
    if ((i == 0 ? kb1 : kb2) > 0) z[hi[i] + 1] = sign * w0 / hs[i]->stiffness_n_per_m[1];
    z[hi[i] + 2] = bl.force_n[i][2] / hs[i]->stiffness_n_per_m[2];
    z[hi[i] + 3] = bl.moment_n_m[i][0] / hs[i]->tilt_stiffness_n_m_per_rad;
    z[hi[i] + 4] = bl.moment_n_m[i][1] / hs[i]->tilt_stiffness_n_m_per_rad;
  }
  z[y1] = (kb1 > 0 ? -w0 / kb1 : 0) + z[h1 + 1];
  z[y2] = (kb2 > 0 ? w0 / kb2 : 0) + z[h2 + 1];
  // delta needed: W0 = k_mean (delta - b)  ->  put it on the driven gear's twist (with the
  // static correction's residual spring in series).
  const double delta =
      w0 / p_.stiffness.mean_n_per_m() + w0 * mesh_residual_compliance(total_angle_rad(0, z)) + p_.backlash_half_m;
  z[th2] = -(delta - z[y1] + z[y2]) / rb2_;
  if (p_.motor_stiffness_n_m_per_rad > 0) z[th1] = 0;
  if (flex_) {  // the body statically deflected by the static mesh force at t = 0
    Eigen::VectorXd g(flex_->count());
    flex_->mesh_modal_force_per_n(total_angle_rad(0, z), g);
    z.segment(modal_offset(), flex_->count()) = (w0 * g.array() / flex_->omega_rad_per_s.array().square()).matrix();
    // The mesh sees that deflection: twist the driven gear by it too, so W stays W0.
    z[th2] -= g.dot(z.segment(modal_offset(), flex_->count())) / rb2_;
  }
  return z;
}

}  // namespace pdrig::sim::gear
