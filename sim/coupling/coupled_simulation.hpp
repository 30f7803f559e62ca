#pragma once
// Co-simulation of the gear pair and the damper (docs/model.md section 7), staggered
// with a fixed coupling interval dt_c: over [t, t + dt_c] the gear model (with its own
// adaptive integrator) advances under the damper load of the previous interval; the
// damper then advances over the same interval following the gear's motion and returns
// its mean load for the next one. The scheme is first order in dt_c (the load lags by
// one interval), which the convergence test checks. Energy bookkeeping: the work the
// damper load does on the gear, the energy the damper dissipated and its stored energy
// are accumulated; over a steady stretch the damper's dissipation equals the work the
// gear does on it.
// A two-way flexible driver (GearPairModel::set_flexible_driver) is part of the gear model:
// its modal states ride in the gear ODE, the damper's modal force (DamperLoad::modal_force)
// is held over the next interval like its resultant, and the motion handed to the damper
// carries the modal state (GearMotion::modal_*). The damper's axial force and tilting
// moments (DamperLoad::axial_tilt) reach the housing the same way.

#include <functional>
#include <optional>
#include <vector>

#include "sim/coupling/damper_subsystem.hpp"
#include "sim/gear/gear_pair_model.hpp"
#include "sim/gear/sensor_record.hpp"

namespace pdrig::sim::coupling {

struct CoupledOptions {
  double coupling_interval_s = 1e-4;
  double sample_rate_hz = 6400;        ///< output; 1/rate must be a multiple of the interval
  double duration_s = 1.0;             ///< recorded, after the warm-up
  double warmup_s = 0.0;
  int sensor_gear = 1;                 ///< whose centre acceleration is recorded
  double rtol = 1e-7;
  /// The frozen-bed control: the damper's bed is glued at the recorded stretch's start
  /// (DamperSubsystem::freeze_bed), having settled through the warm-up.
  bool freeze_bed = false;
};

/// The particles' energy balance over the recorded stretch, load scale applied [J], two ways:
///   gear-fixed frame: frame_body_work + elastic_walls_work = dissipated + frame_kinetic_change
///                     + elastic_change + frame_residual
///   inertial frame:   walls_work + gravity_work = dissipated + inertial_kinetic_change + elastic_change
///                     + inertial_residual
/// walls_work is the work of the cavity walls on the particles: of the damper gear's rigid
/// motion, from the load the damper returned for each interval and the gear's velocities
/// over it (trapezoid), plus elastic_walls_work, that of walls deforming in the gear-fixed
/// frame (FlexibleGear "full"; the DEM's own sum). The gear felt the rigid part's load one
/// interval later (work_on_gear_j), so coupling_excess = walls_work - elastic_walls_work +
/// work_on_gear is what the particles received that the gear did not give (the staggered
/// scheme's energy error). Walls that follow the body's rigid part (FlexibleGear
/// "rigid_part") move through the frame's acceleration: their work is in frame_body_work,
/// not in walls_work, and inertial_residual holds it.
struct CoupledEnergyBalance {
  double walls_work_j = 0, elastic_walls_work_j = 0, gravity_work_j = 0, frame_body_work_j = 0;
  double dissipated_j = 0, dissipated_normal_j = 0, dissipated_friction_j = 0, dissipated_rolling_j = 0;
  double frame_kinetic_change_j = 0, inertial_kinetic_change_j = 0, elastic_change_j = 0;
  double frame_residual_j = 0, inertial_residual_j = 0, coupling_excess_j = 0;
};

struct CoupledResult {
  double sample_rate_hz = 0;
  gear::SensorRecord sensors;                ///< gear centre, bearing cap, bearing forces per sample
  std::vector<double> damper_force_n;        ///< interleaved x, y, per sample (mean of its interval)
  std::vector<double> damper_torque_n_m;
  double work_on_gear_j = 0;                 ///< by the damper load, recorded stretch
  double dissipated_j = 0;                   ///< by the damper, recorded stretch
  double stored_change_j = 0;                ///< damper stored energy, end - start of the recording
  /// When the damper has the figures (DamperSubsystem::energy_state), recorded stretch.
  std::optional<CoupledEnergyBalance> energy;
  /// Gamma by component of the cavity walls over the recorded samples (wall_gamma.hpp),
  /// when the damper has walls (DamperSubsystem::wall_gamma).
  std::optional<WallGamma> wall_gamma;
  double gear_seconds = 0, damper_seconds = 0;  ///< wall time split
  /// Flexible driver in the gear model (two-way), recorded stretch (GearPairModel top
  /// comment): change of the driver energy = work in - modal damping + rotation work.
  double driver_energy_change_j = 0, driver_work_in_j = 0, driver_modal_damping_j = 0, driver_rotation_work_j = 0;
};

/// The damper sits in gear model.params().damper_gear (1 the driver, 2 the driven gear: the
/// motion handed to the damper is that gear's, its load enters that gear's equations; a
/// flexible driver's modes are handed over only when the driver carries it).
/// progress(simulated_s, total_s).
CoupledResult run_coupled(const gear::GearPairModel& model, DamperSubsystem& damper,
                          const CoupledOptions& options,
                          const std::function<void(double, double)>& progress = {});

}  // namespace pdrig::sim::coupling
