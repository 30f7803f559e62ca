#include "sim/coupling/coupled_simulation.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "config/value_text.hpp"
#include "sim/gear/dormand_prince.hpp"

namespace pdrig::sim::coupling {

using gear::dof_count;

namespace {

// The motion of the damper gear (params().damper_gear). Angles, speeds and torques of the
// damper side are about +z of the model axes, the driver's sense of rotation; the driven
// gear of the external pair turns the other way, so its angle, speed and angular
// acceleration enter with the sign -1 (damper_sense) and its torque leaves with it.
double damper_sense(const gear::GearPairModel& m) { return m.params().damper_gear == 2 ? -1.0 : 1.0; }

GearMotion motion_of(const gear::GearPairModel& m, double t, const Eigen::VectorXd& z,
                     const Eigen::VectorXd& dz) {
  const bool driven = m.params().damper_gear == 2;
  const int x = driven ? gear::x2 : gear::x1, y = driven ? gear::y2 : gear::y1, th = driven ? gear::th2 : gear::th1;
  const auto& geo = m.params().geometry;
  const double ratio = driven ? static_cast<double>(geo.driver_teeth) / geo.driven_teeth : 1.0;
  const double sense = damper_sense(m);
  GearMotion g;
  g.t_s = t;
  g.centre_m = {z[x], z[y]};
  g.centre_velocity_m_per_s = {z[dof_count + x], z[dof_count + y]};
  g.centre_acceleration_m_per_s2 = {dz[dof_count + x], dz[dof_count + y]};
  const double omega0 = m.params().driver_speed_rpm * 2 * M_PI / 60 * ratio;
  g.angle_rad = sense * (omega0 * t + z[th]);
  g.speed_rad_per_s = sense * (omega0 + z[dof_count + th]);
  g.angular_acceleration_rad_per_s2 = sense * dz[dof_count + th];
  g.mesh_force_n = m.mesh_force_n(t, z);
  if (const auto* f = m.flexible_driver(); f && !driven) {
    g.modal_q = z.segment(m.modal_offset(), f->count());
    g.modal_q_dot = z.segment(m.modal_velocity_offset(), f->count());
    g.modal_q_ddot = dz.segment(m.modal_velocity_offset(), f->count());
    g.modal_dissipated_j = z[m.energy_offset() + 1];
  }
  return g;
}

// The balance of CoupledEnergyBalance from the damper's state at the recording's start and end;
// walls_work_j: the rigid walls' part.
CoupledEnergyBalance energy_balance(const DamperEnergyState& a, const DamperEnergyState& b, double walls_work_j,
                                    double work_on_gear_j) {
  CoupledEnergyBalance e;
  e.elastic_walls_work_j = b.frame_wall_work_j - a.frame_wall_work_j;
  e.walls_work_j = walls_work_j + e.elastic_walls_work_j;
  e.gravity_work_j = -(b.gravity_potential_j - a.gravity_potential_j);
  e.frame_body_work_j = b.frame_body_work_j - a.frame_body_work_j;
  e.dissipated_normal_j = b.dissipated_normal_j - a.dissipated_normal_j;
  e.dissipated_friction_j = b.dissipated_friction_j - a.dissipated_friction_j;
  e.dissipated_rolling_j = b.dissipated_rolling_j - a.dissipated_rolling_j;
  e.dissipated_j = e.dissipated_normal_j + e.dissipated_friction_j + e.dissipated_rolling_j;
  e.frame_kinetic_change_j = b.frame_kinetic_j - a.frame_kinetic_j;
  e.inertial_kinetic_change_j = b.inertial_kinetic_j - a.inertial_kinetic_j;
  e.elastic_change_j = b.elastic_j - a.elastic_j;
  e.frame_residual_j = e.frame_body_work_j + e.elastic_walls_work_j - (e.dissipated_j + e.frame_kinetic_change_j + e.elastic_change_j);
  e.inertial_residual_j =
      e.walls_work_j + e.gravity_work_j - (e.dissipated_j + e.inertial_kinetic_change_j + e.elastic_change_j);
  e.coupling_excess_j = walls_work_j + work_on_gear_j;
  return e;
}

}  // namespace

CoupledResult run_coupled(const gear::GearPairModel& m, DamperSubsystem& damper, const CoupledOptions& o,
                          const std::function<void(double, double)>& progress) {
  const double dtc = o.coupling_interval_s;
  if (!(dtc > 0) || !(o.sample_rate_hz > 0) || !(o.duration_s > 0) || o.warmup_s < 0)
    throw std::invalid_argument("coupled simulation: coupling interval " + config::value_text(dtc) + " s, sample rate " +
                                config::value_text(o.sample_rate_hz) + " Hz, duration " + config::value_text(o.duration_s) +
                                " s, warm-up " + config::value_text(o.warmup_s) + " s: all must be > 0 (warm-up >= 0)");
  const double per_sample = 1.0 / (o.sample_rate_hz * dtc);
  const long long intervals_per_sample = std::llround(per_sample);
  if (intervals_per_sample < 1 || std::abs(per_sample - intervals_per_sample) > 1e-9 * per_sample)
    throw std::invalid_argument("coupled simulation: the output period (" + config::value_text(1.0 / o.sample_rate_hz) +
                                " s) must be a whole number of coupling intervals (" + config::value_text(dtc) + " s)");

  DamperLoad load;  // of the previous interval
  const double sense = damper_sense(m);  // DamperLoad::torque_n_m is about +z: into the gear's sense
  gear::DormandPrince dp(
      [&m, &load, sense](double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) {
        m.rhs(t, y, dy, load.force_n, sense * load.torque_n_m,
              load.modal_force.size() ? &load.modal_force : nullptr, load.axial_tilt);
      },
      {o.rtol, 1e-15, 0.125 / m.mesh_frequency_hz()});
  Eigen::VectorXd z = m.static_state(), dz(m.state_size());
  double t = 0;
  m.rhs(t, z, dz, load.force_n, sense * load.torque_n_m);
  GearMotion before = motion_of(m, t, z, dz);

  CoupledResult r;
  r.sample_rate_hz = o.sample_rate_hz;
  const long long warm = std::llround(o.warmup_s / dtc);
  const long long total = warm + std::llround(o.duration_s * o.sample_rate_hz) * intervals_per_sample;
  using clock = std::chrono::steady_clock;
  double stored0 = 0, dissipated0 = 0, walls_work = 0;
  std::optional<DamperEnergyState> energy0;
  const int oe = m.energy_offset();
  Eigen::Vector4d driver0 = Eigen::Vector4d::Zero();  // energy, in, damping, rotation at the warm-up's end
  auto driver_energies = [&] {
    return m.flexible_driver() ? Eigen::Vector4d(m.driver_energy_j(t, z), z[oe], z[oe + 1], z[oe + 2])
                               : Eigen::Vector4d::Zero();
  };
  for (long long i = 0; i < total; ++i) {
    if (i == warm) {
      if (o.freeze_bed) damper.freeze_bed();
      stored0 = damper.stored_energy_j();
      dissipated0 = damper.dissipated_j();
      energy0 = damper.energy_state(before);
      driver0 = driver_energies();
    }
    const double t1 = (i + 1) * dtc;
    auto c0 = clock::now();
    double a = t;
    for (double j : m.stiffness_jumps(t, t1)) {
      dp.advance(a, j, z);
      a = j;
    }
    dp.advance(a, t1, z);
    m.rhs(t1, z, dz, load.force_n, sense * load.torque_n_m, load.modal_force.size() ? &load.modal_force : nullptr,
          load.axial_tilt);
    const GearMotion after = motion_of(m, t1, z, dz);
    auto c1 = clock::now();
    const DamperLoad applied = load;
    load = damper.advance(before, after);
    auto c2 = clock::now();
    r.gear_seconds += std::chrono::duration<double>(c1 - c0).count();
    r.damper_seconds += std::chrono::duration<double>(c2 - c1).count();
    if (i >= warm) {
      // Work of the load applied during this interval (trapezoid on the velocities).
      const Eigen::Vector2d v = 0.5 * (before.centre_velocity_m_per_s + after.centre_velocity_m_per_s);
      const double w = 0.5 * (before.speed_rad_per_s + after.speed_rad_per_s);
      r.work_on_gear_j += (applied.force_n.dot(v) + applied.torque_n_m * w) * dtc;
      walls_work -= (load.force_n.dot(v) + load.torque_n_m * w) * dtc;  // this interval's own load
      if ((i - warm + 1) % intervals_per_sample == 0) {
        r.sensors.push(m, o.sensor_gear, t1, z, dz, applied.axial_tilt);
        r.damper_force_n.push_back(load.force_n[0]);
        r.damper_force_n.push_back(load.force_n[1]);
        r.damper_torque_n_m.push_back(load.torque_n_m);
        damper.sample_wall_acceleration(after);
        if (progress) progress((i - warm + 1) * dtc, o.duration_s);
      }
    }
    before = after;
    t = t1;
  }
  r.stored_change_j = damper.stored_energy_j() - stored0;
  const Eigen::Vector4d driver1 = driver_energies() - driver0;
  r.driver_energy_change_j = driver1[0];
  r.driver_work_in_j = driver1[1];
  r.driver_modal_damping_j = driver1[2];
  r.driver_rotation_work_j = driver1[3];
  r.dissipated_j = damper.dissipated_j() - dissipated0;
  r.wall_gamma = damper.wall_gamma();
  if (const auto energy1 = damper.energy_state(before); energy0 && energy1)
    r.energy = energy_balance(*energy0, *energy1, walls_work, r.work_on_gear_j);
  return r;
}

}  // namespace pdrig::sim::coupling
