#pragma once
// The interface between the gear dynamics and whatever sits in the gear's lightening
// hole (docs/model.md section 7). Per coupling interval the gear model hands over the
// rigid motion of the damper gear at the interval's start and end; the subsystem
// advances over the interval following that motion and returns the mean load it put
// on the gear over the interval and the energy it dissipated. Gear-fixed quantities
// use the inertial x (across) / y (along the line of action) axes of the gear model.
// Rotations (angle, speed, angular acceleration, torque) are about +z of the model axes,
// the driver's sense of rotation: for a damper in the driven gear (GearPairParams::
// damper_gear = 2), which turns the other way, the angle and speed are negative and the
// coupling turns the torque into the driven gear's sense. Units: SI.

#include <optional>

#include <Eigen/Dense>

#include "sim/coupling/wall_gamma.hpp"

namespace pdrig::sim::coupling {

/// Rigid motion of the damper gear at one instant.
struct GearMotion {
  double t_s = 0;
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();            ///< centre displacement (x, y)
  Eigen::Vector2d centre_velocity_m_per_s = Eigen::Vector2d::Zero();
  Eigen::Vector2d centre_acceleration_m_per_s2 = Eigen::Vector2d::Zero();
  double angle_rad = 0;                ///< total rotation angle (nominal + vibration), about +z
  double speed_rad_per_s = 0;          ///< total angular velocity, about +z
  double angular_acceleration_rad_per_s2 = 0;
  /// Mesh force W of the lumped model [N] (GearPairModel::mesh_force_n), >= 0 while the
  /// teeth push: the damper gear (the driver) feels -W along +y (the line of action) at
  /// the pitch point, torque -r_b1 W in its sense of rotation.
  double mesh_force_n = 0;
  /// Flexible driver in the gear model (two-way, GearPairModel::set_flexible_driver): its
  /// modal coordinates eta, eta', eta'' [sqrt(kg) m, /s, /s^2]; empty otherwise.
  Eigen::VectorXd modal_q, modal_q_dot, modal_q_ddot;
  double modal_dissipated_j = 0;  ///< its modal damping since the start [J]
  /// Elastic motion of the cavity walls on top of the rigid gear motion, as far as the
  /// damper follows it (FlexibleGear): acceleration of the gear-fixed point at the gear
  /// axis origin [m/s^2] and angular acceleration about the gear axis [rad/s^2], of the
  /// rigid motion that fits the cavity wall's elastic displacement; gear-fixed axes.
  Eigen::Vector3d wall_elastic_acceleration_m_per_s2 = Eigen::Vector3d::Zero();
  double wall_elastic_angular_acceleration_rad_per_s2 = 0;
};

/// Mean load on the gear over an interval, from the damper.
struct DamperLoad {
  Eigen::Vector2d force_n = Eigen::Vector2d::Zero();   ///< on the gear centre, (x, y)
  double torque_n_m = 0;                               ///< about the gear axis, +z (the driver's sense of rotation)
  /// Axial force [N] and tilting moments about the inertial x and y axes [N m], about the
  /// gear axis origin of the damper's frame (taken as the driver's bearing centre): they
  /// reach the housing (GearPairModel::rhs, external_axial_tilt).
  Eigen::Vector3d axial_tilt = Eigen::Vector3d::Zero();
  /// Two-way flexible driver only: the modal force Phi^T F of the damper's nodal loads
  /// (gear-fixed), held over the next interval by the gear model; empty: none.
  Eigen::VectorXd modal_force;
};

/// The damper's energy figures at one instant, for the loop's closed energy balance
/// (CoupledResult::energy): load scale applied [J]; the work and dissipation terms are
/// cumulative since the subsystem was built, the others are the state now.
struct DamperEnergyState {
  double dissipated_normal_j = 0, dissipated_friction_j = 0, dissipated_rolling_j = 0;
  /// Work of gravity and of the gear-fixed frame's fictitious forces (centrifugal, Euler,
  /// the axis origin's acceleration; Coriolis does none) on the particles, in that frame.
  double frame_body_work_j = 0;
  /// Work of walls that move in that frame (deforming walls, FlexibleGear "full") on the particles.
  double frame_wall_work_j = 0;
  double frame_kinetic_j = 0;     ///< kinetic energy relative to the gear-fixed frame (translation and spin)
  double elastic_j = 0;           ///< stored in the contact springs
  /// Kinetic energy in the inertial frame: the frame's rotation and the gear centre's
  /// velocity (the GearMotion given) added to the relative motion.
  double inertial_kinetic_j = 0;
  double gravity_potential_j = 0; ///< -M g . x_cm, the particles' centre of mass in the inertial frame
};

class DamperSubsystem {
 public:
  virtual ~DamperSubsystem() = default;
  /// Advances over [start.t_s, end.t_s] following the gear motion (interpolated
  /// linearly in between); returns the interval's mean load on the gear.
  virtual DamperLoad advance(const GearMotion& start, const GearMotion& end) = 0;
  /// Energy stored in the subsystem now (kinetic + elastic) [J] and energy dissipated
  /// since it was built [J], for the loop's energy bookkeeping (read at the start and
  /// the end of the recorded stretch only: they may be costly).
  virtual double stored_energy_j() const = 0;
  virtual double dissipated_j() const = 0;
  /// The energy figures at the end of the last interval, `now` being the gear motion
  /// there; nullopt when the subsystem has none (then the loop writes no balance).
  virtual std::optional<DamperEnergyState> energy_state(const GearMotion& /*now*/) const { return std::nullopt; }
  /// Samples the cavity wall's vibration acceleration at `now`, the end of the last
  /// interval advanced, for the run's Gamma by component (wall_gamma.hpp); the loop calls it
  /// at each recorded sample. A subsystem without cavity walls ignores it.
  virtual void sample_wall_acceleration(const GearMotion& /*now*/) {}
  /// The Gamma of the samples taken; nullopt without any (or without walls).
  virtual std::optional<WallGamma> wall_gamma() const { return std::nullopt; }
  /// Glues a particle bed where it lies (the frozen-bed control, sim/coupling/frozen_bed.hpp);
  /// the loop calls it at the recorded stretch's start with CoupledOptions::freeze_bed. A
  /// subsystem without particles ignores it.
  virtual void freeze_bed() {}
};

}  // namespace pdrig::sim::coupling
