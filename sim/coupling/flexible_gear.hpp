#pragma once
// The damper gear as a flexible body in the coupling loop (PHYSICS.md section 7, steps 3-4):
// a DamperSubsystem decorator around an optional DEM damper (none for the no-particle
// baseline) that puts the particle and mesh loads on the clamped-at-the-bore finite-element
// body (FlexibleBodyModel, sim/coupling/flexible_body.hpp), advances its modes and hands
// the lumped gear model the force the body transmits to the hub.
//
// Per coupling interval [t0, t1] (gear-fixed = co-rotating frame of the DEM and the mesh):
//  (a) particles: the DEM damper's MEAN per-triangle wall force f_t and moment m_t (about
//      the triangle centroid) over the interval (DemDamper::keep_triangle_loads; O(T) per
//      DEM step, so the load is the interval's impulse / dt like the lumped load, not a
//      noisy end-of-interval sample of impulsive contacts). Each triangle's load becomes
//      one contact at its centre of pressure c + n x m_t,tangential / (f.n) (clamped to the
//      triangle; drilling moment dropped, as in section 5), then
//        - slice mode (periodic DEM slice of length s, load_scale = L_cav / s): replicated at
//          K axial stations over the FE cavity, z_k = z_lo + (k + (z - z_slice)/s) L_cav/K,
//          same x, y, force f load_scale / K each, on the FE cavity triangle containing (or
//          nearest to) the point;
//        - direct mode (DEM walls = the FE cavity surface, same element ids): on its own
//          FE triangle, force f load_scale;
//      mapped to nodal forces with the section-5 shape-function mapping and held constant
//      over the interval.
//  (b) mesh force W (GearMotion::mesh_force_n) on the rim at the pitch point: inertial
//      angle alpha (working pressure angle; the line of action is +y, tangent to the base
//      circle at (r_b1, 0)), gear-fixed angle alpha - theta(t), force (0, -W) turned into the
//      gear-fixed axes, spread over the face width (FlexibleBodyModel::add_rim_force);
//      linear between the interval's end values.
//  (c) base excitation: the hub's rigid acceleration loads the modes with
//      -L^T [a_x, a_y, theta''] (gear-fixed axes), linear over the interval (exact: the
//      gear model's end values). Centrifugal (static at constant speed), Coriolis and
//      spin-softening terms of the rotating frame are neglected: Omega / omega_1 < 1e-2.
//  Modal forces p = Phi^T F, advanced with fem::ModalIntegrator (exact for loads linear
//  in the interval). The body starts in static equilibrium with the first interval's load.
//  Back to the lumped model, mode-acceleration form (kept modes dynamic, the rest static):
//  force on the hub = applied load resultant - sum_r L_r q_r''. The lumped model already
//  carries the mesh force, the inner damper's load is the particle resultant, so the
//  returned load = inner load + correction. Of -sum L_r q_r'', the part -(L^T L) a_hub
//  (the kept modes' effective mass riding on the hub, 78 % of the paper gear's inertia for
//  its first mode) is carried IMPLICITLY by the lumped model, whose driver mass and inertia
//  are reduced by L^T L (with_flexible_driver()); handing it over one interval late makes the
//  staggered loop unstable (added-mass instability). So the correction is the interval mean
//      -L^T (q'(t1) - q'(t0)) / (t1 - t0) - (L^T L) mean(a_hub)
//  = mean of sum_r L_r (w_r^2 q_r + 2 zeta w_r q_r' - p_r): the modes act on the hub
//  through their springs, a coupling the one-interval lag keeps stable for w h < ~1.
//  Turned into inertial axes at the mid angle. The recorded sensor stays the lumped
//  gear-centre acceleration, which with feedback includes the body's dynamics.
//  STATUS (measured, tests/verification/flexible_body): fed back with the loop's
//  one-interval lag this spring coupling is UNSTABLE for the paper gear at practical
//  intervals: a spring coupling delayed by h acts as damping zeta ~ -w h / 2 (w h ~ 0.5-1
//  here, against zeta = 0.02), so the gear response diverges within a few mesh periods.
//  feedback therefore defaults to off (one-way: the body follows the lumped hub and the
//  loads, the correction/transmitted force is reported, the lumped model is unchanged).
//  Two-way coupling needs the kept modes integrated together with the lumped ODE (modal
//  DOFs in GearPairModel::rhs), not staggered.
//  NOT done here: the elastic wall displacement is NOT fed back into the DEM walls (rigid
//  walls); cavity_displacement_*_m() report it so that a later step can judge whether it
//  matters. Mesh friction (across the line of action) is not applied to the body.
// Energies (modal part, exact per interval by Van Loan's integrals of the piecewise-linear
// modal state): work in = int p . q' dt, dissipated = int sum 2 zeta w q'^2 dt, stored =
// 1/2 sum (q'^2 + w^2 q^2); work in = stored change + dissipated to round-off.
// Units: SI.
#include <filesystem>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "config/params.hpp"
#include "sim/coupling/damper_subsystem.hpp"
#include "sim/coupling/dem_damper.hpp"
#include "sim/coupling/flexible_body.hpp"
#include "sim/fem/mode_superposition.hpp"
#include "sim/gear/gear_geometry.hpp"
#include "sim/gear/gear_pair_model.hpp"

namespace pdrig::sim::coupling {

struct FlexibleGearOptions {
  double coupling_interval_s = 0;
  double pressure_angle_rad = 0;  ///< working pressure angle: the pitch point's inertial angle
  int axial_stations = 0;         ///< slice mode K; 0: round(load_scale)
  /// Add the correction to the load handed to the gear (needs the reduced driver of
  /// with_flexible_driver). Off: one-way coupling, the correction is only reported.
  bool feedback = false;
};

class FlexibleGear final : public DamperSubsystem {
 public:
  /// inner may be null (no particles). Throws std::invalid_argument when the DEM walls are
  /// neither a periodic slice lying on the FE cavity nor the FE cavity surface itself.
  FlexibleGear(std::shared_ptr<const FlexibleBodyModel> model, std::unique_ptr<DemDamper> inner,
               const FlexibleGearOptions& options);

  DamperLoad advance(const GearMotion& start, const GearMotion& end) override;
  double stored_energy_j() const override;  ///< inner (+ modal with feedback)
  double dissipated_j() const override;     ///< inner (+ modal damping with feedback)

  const FlexibleBodyModel& model() const { return *model_; }
  DemDamper* inner() { return inner_.get(); }
  bool slice_mode() const { return slice_; }
  int axial_stations() const { return stations_; }

  double modal_energy_j() const;
  double modal_work_in_j() const { return work_in_j_; }
  /// Modal energy of the static start state (set by the first advance()).
  double initial_modal_energy_j() const { return initial_energy_j_; }
  double modal_dissipated_j() const { return dissipated_j_; }
  const Eigen::VectorXd& q() const { return integrator_.q(); }
  const Eigen::VectorXd& q_dot() const { return integrator_.q_dot(); }

  /// The last interval's flexible correction (inertial axes, what was added to the inner load).
  const DamperLoad& last_correction() const { return correction_; }
  /// Sum of the last interval's particle nodal forces [N, gear-fixed] (scaled).
  const Eigen::Vector3d& last_particle_nodal_sum_n() const { return particle_sum_; }
  /// Elastic acceleration of the sensor node at the last interval end [m/s^2, gear-fixed axes].
  const Eigen::Vector3d& sensor_elastic_acceleration_m_per_s2() const { return sensor_accel_; }
  /// max |u| over the cavity nodes at the last interval end, and its peak since built [m].
  double cavity_displacement_max_m() const { return cavity_u_; }
  double cavity_displacement_peak_m() const { return cavity_u_peak_; }
  /// Wall time spent outside the inner damper (mapping, modes) [s].
  double flexible_seconds() const { return seconds_; }

 private:
  void add_particle_loads(Eigen::VectorXd& load);
  Eigen::VectorXd mesh_and_base_forces(const GearMotion& g) const;

  std::shared_ptr<const FlexibleBodyModel> model_;
  std::unique_ptr<DemDamper> inner_;
  FlexibleGearOptions opt_;
  fem::ModalIntegrator integrator_;
  std::vector<Eigen::Matrix4d> work_form_, dissipation_form_;  // per mode, Van Loan
  bool slice_ = false, started_ = false;
  int stations_ = 1;
  double slice_lo_m_ = 0, slice_len_m_ = 0;
  std::vector<Eigen::Vector3d> dem_centroid_, dem_normal_;
  std::vector<std::array<Eigen::Vector3d, 3>> dem_vertices_;
  std::vector<int> direct_triangle_;   // direct mode: DEM triangle -> FE cavity triangle
  std::vector<int> cache_;             // slice mode: (DEM triangle, station) -> FE triangle
  std::vector<std::vector<fem::ContactLoad>> per_fe_;  // contacts grouped per FE triangle
  std::vector<int> touched_;
  double work_in_j_ = 0, dissipated_j_ = 0, seconds_ = 0, initial_energy_j_ = 0;
  DamperLoad correction_;
  Eigen::Vector3d particle_sum_ = Eigen::Vector3d::Zero(), sensor_accel_ = Eigen::Vector3d::Zero();
  double cavity_u_ = 0, cavity_u_peak_ = 0;
};

/// Builds the flexible gear of one run from the case's `flexible_body` object
/// (docs/flexible-body.md). `model` may be given to share one built body across runs
/// (build it with build_flexible_body_model(flexible_body_spec_from_params(...))); when
/// null it is built here (seconds). `geometry` is the lumped pair's: its working pressure
/// angle places the pitch point, and its driver pitch radius must match the body's rim
/// (1 %). The inner damper's load_scale sets the slice replication.
std::unique_ptr<FlexibleGear> make_flexible_gear(const config::Params& flexible_body,
                                                 const std::filesystem::path& base_dir,
                                                 std::unique_ptr<DemDamper> inner_or_null,
                                                 double coupling_interval_s, const gear::GearPairGeometry& geometry,
                                                 std::shared_ptr<const FlexibleBodyModel> model = nullptr);

/// The lumped pair to run with a FlexibleGear: the driver's mass and inertia less the kept
/// modes' effective (added) mass L^T L (mean of x and y) and inertia (rz), which the modes
/// carry. Throws std::invalid_argument if that leaves no rigid mass.
gear::GearPairParams with_flexible_driver(gear::GearPairParams pair, const FlexibleBodyModel& model);

}  // namespace pdrig::sim::coupling
