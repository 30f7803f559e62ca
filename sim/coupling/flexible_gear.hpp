#pragma once
// The damper gear as a flexible body in the coupling loop (docs/model.md section 7, steps 3-4):
// a DamperSubsystem decorator around an optional DEM damper (none for the no-particle
// baseline) that puts the particle and mesh loads on the clamped-at-the-bore finite-element
// body (FlexibleBodyModel, sim/coupling/flexible_body.hpp). Two-way (default) the modes are
// integrated inside the gear ODE and this object supplies their particle load; one-way it
// advances them itself, following the lumped hub, and only reports what they transmit.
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
//      over the interval. The mapping is linear in the force, so it is precomputed: the
//      modal force of a unit force at each DEM triangle vertex (with its K images), built
//      once per run; per interval the centre of pressure's barycentric weights interpolate
//      between them (3 small products per loaded triangle instead of K shape-function
//      mappings). Exact for shape functions linear over the DEM triangle, otherwise
//      second order in the DEM triangle size over the FE element size, the same order as
//      lumping the triangle's contacts into one force; FlexibleGearOptions::
//      exact_load_mapping maps each interval directly (the reference the tests compare with).
//  (b) mesh force W (GearMotion::mesh_force_n) on the rim at the pitch point: inertial
//      angle alpha (working pressure angle; the line of action is +y, tangent to the base
//      circle at (r_b1, 0)), gear-fixed angle alpha - theta(t), force (0, -W) turned into the
//      gear-fixed axes, spread over the face width (FlexibleBodyModel::add_rim_force);
//      linear between the interval's end values.
//  (c) base excitation: the hub's rigid acceleration loads the modes with
//      -L^T [a_x, a_y, theta''] (gear-fixed axes), linear over the interval (exact: the
//      gear model's end values). Centrifugal (static at constant speed), Coriolis and
//      spin-softening terms of the rotating frame are neglected: Omega / omega_1 < 1e-2.
//  Two ways to run it (FlexibleGearOptions::coupling, JSON "coupling"):
//  TWO-WAY (default): the kept modes are states of the gear ODE (GearPairModel::
//  set_flexible_driver with flexible_driver_modes() below; the monolithic hub + modes
//  equations are in gear_pair_model.hpp). The gear model evaluates (b) at every right-hand
//  side call and carries (c) implicitly through the coupled mass matrix [[M_rr, L^T],
//  [L, I]]; this object only maps (a) to the modal force p_particles = Phi^T F of the
//  interval, handed back in DamperLoad::modal_force and held by the gear model over the
//  next interval (the same one-interval lag as the particle resultant, which stays the
//  DEM's), and reads eta, eta', eta'' back from GearMotion for its reports. The recorded
//  gear-centre acceleration then includes the body's dynamics.
//  ONE-WAY: the body follows the lumped hub and the loads; the lumped model is unchanged.
//  Modal forces p = Phi^T F of (a)-(c), advanced with fem::ModalIntegrator (exact for loads
//  linear in the interval); the body starts in static equilibrium with the first interval's
//  load. The force it transmits to the hub (mode-acceleration form, applied resultant -
//  sum_r L_r q_r''), is only reported: last_correction() = interval mean of -sum L_r q_r''
//  less the added-mass part -(L^T L) mean(a_hub), inertial axes at the mid angle.
//  Why not staggered feedback of that correction (measured, earlier version): fed back one
//  interval late, the added-mass part -(L^T L) a_hub (78 % of the paper gear's inertia in
//  its first mode) is an added-mass instability, and even with it carried implicitly (driver
//  reduced by L^T L) the remaining spring coupling delayed by h acts as damping
//  zeta ~ -w h / 2 (w h ~ 0.5-1 at practical intervals, against zeta = 0.02), so the gear
//  response diverged within a few mesh periods. The monolithic two-way form has no lag in
//  the body-hub coupling, hence no such instability.
//  (d) elastic walls (step 2 of section 7; elastic_walls, JSON "elastic_walls"): the DEM
//      walls follow the RIGID PART of the cavity's elastic motion, the area-weighted
//      least-squares translation t and rotation theta about the cavity centroid c of the
//      cavity nodes' displacement (FlexibleBodyModel::cavity_rigid_shapes): the gear-fixed
//      frame of the DEM gets the extra point acceleration t'' - theta_z'' z x c at the axis
//      origin and the angular acceleration theta_z'' (GearMotion::wall_elastic_*), interval
//      means of the modal accelerations. So the particles feel the cavity's elastic
//      acceleration, which is what matters at micrometre amplitudes (a wall moving 3 um at
//      500 Hz accelerates at 30 m/s^2, the order of the rigid vibration); the wall shape
//      stays rigid. Not followed: the tilt theta_x, theta_y (the engine's frame turns about
//      z only) and the deformation; cavity_unfollowed_peak_m() reports their size. To have
//      the modes of the interval before the DEM runs, one-way integrates them first with
//      the particle modal load of the PREVIOUS interval (two-way's lag), then the DEM.
//      FULL (full_walls, JSON "full"): instead, every DEM wall vertex moves with the body's
//      elastic displacement there, u_v = S_v q, S_v the adjoint of the particle load map (a):
//      the modal displacement interpolated with the same shape functions at the vertex (in
//      slice mode the mean over its K station images, each of which carries 1/K of the load),
//      so the wall's elastic motion does on the particles the work their loads do on the
//      modes. Per interval the vertices move linearly from S q(t0) to S q(t1) (velocity
//      their difference / interval; dem::Engine::set_wall_deformation), the frame gets no
//      elastic acceleration, and the particles feel the cavity's ovalisation and the web's
//      modes through their wall contacts (rigid part, tilt and deformation alike).
//  Mesh friction (across the line of action) is not applied to the body (it acts on the
//  hub only).
// Energies, one-way (modal part, exact per interval by Van Loan's integrals of the
// piecewise-linear modal state): work in = int p . q' dt, dissipated = int sum 2 zeta w q'^2
// dt, stored = 1/2 sum (q'^2 + w^2 q^2); work in = stored change + dissipated to round-off.
// Two-way: the driver's balance is the gear model's (CoupledResult::driver_*); here the
// modal energy and the modal damping are read from the gear state. stored_energy_j() and
// dissipated_j() are the inner damper's in both ways (the loop's particle bookkeeping).
// Units: SI.
#include <filesystem>
#include <memory>
#include <string>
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

enum class FlexibleCoupling { one_way, two_way };

struct FlexibleGearOptions {
  double coupling_interval_s = 0;
  double pressure_angle_rad = 0;  ///< working pressure angle: the pitch point's inertial angle
  int axial_stations = 0;         ///< slice mode K; 0: round(load_scale)
  /// two_way: the gear model integrates the modes (it must have flexible_driver_modes()
  /// attached); one_way: this object integrates them, the gear model is unchanged. (The
  /// JSON key "coupling" defaults to two_way, and make_flexible_gear and sim_case attach
  /// the modes; this struct defaults to one_way, which needs nothing of the gear model.)
  FlexibleCoupling coupling = FlexibleCoupling::one_way;
  /// The DEM walls follow the rigid part of the cavity's elastic motion (see the top).
  bool elastic_walls = true;
  /// With elastic_walls: the DEM walls deform with the body ((d) FULL at the top).
  bool full_walls = false;
  /// Particle loads mapped at each interval with the shape functions (exact) instead of
  /// interpolated from the precomputed vertex maps ((a) at the top; default).
  bool exact_load_mapping = false;
};

class FlexibleGear final : public DamperSubsystem {
 public:
  /// inner may be null (no particles). Throws std::invalid_argument when the DEM walls are
  /// neither a periodic slice lying on the FE cavity nor the FE cavity surface itself.
  FlexibleGear(std::shared_ptr<const FlexibleBodyModel> model, std::unique_ptr<DemDamper> inner,
               const FlexibleGearOptions& options);

  DamperLoad advance(const GearMotion& start, const GearMotion& end) override;
  double stored_energy_j() const override;  ///< the inner damper's
  double dissipated_j() const override;     ///< the inner damper's
  /// The inner damper's (its inertial terms without the walls' elastic motion).
  std::optional<DamperEnergyState> energy_state(const GearMotion& now) const override {
    return inner_ ? inner_->energy_state(now) : std::nullopt;
  }
  /// The inner damper's walls with the elastic motion they follow at the last interval end:
  /// rigid_part through GearMotion::wall_elastic_*, full through each vertex's S q''.
  void sample_wall_acceleration(const GearMotion& now) override;
  std::optional<WallGamma> wall_gamma() const override { return inner_ ? inner_->wall_gamma() : std::nullopt; }
  void freeze_bed() override {
    if (inner_) inner_->freeze_bed();
  }

  const FlexibleBodyModel& model() const { return *model_; }
  DemDamper* inner() { return inner_.get(); }
  /// full_walls: the displacement of the DEM wall vertices per modal coordinate (3 V x modes,
  /// vertex k's x, y, z in rows 3k..3k+2, gear-fixed); empty otherwise.
  const Eigen::MatrixXd& wall_vertex_shapes() const { return vertex_shapes_; }
  bool slice_mode() const { return slice_; }
  int axial_stations() const { return stations_; }

  FlexibleCoupling coupling() const { return opt_.coupling; }
  double modal_energy_j() const;
  /// One-way only (0 two-way): int p . q' dt, and the modal energy of the static start state.
  double modal_work_in_j() const { return work_in_j_; }
  double initial_modal_energy_j() const { return initial_energy_j_; }
  double modal_dissipated_j() const { return dissipated_j_; }
  const Eigen::VectorXd& q() const { return two_way() ? q_ : integrator_.q(); }
  const Eigen::VectorXd& q_dot() const { return two_way() ? q_dot_ : integrator_.q_dot(); }
  /// The last interval end's modal accelerations.
  Eigen::VectorXd q_ddot() const { return two_way() ? q_ddot_ : integrator_.q_ddot(); }

  /// One-way: the last interval's transmitted-force correction (inertial axes, reported
  /// only). Two-way: -sum L_r q_r'' at the interval end, inertial axes (what the modes put
  /// on the hub beyond the applied loads; already in the gear model).
  const DamperLoad& last_correction() const { return correction_; }
  /// Sum of the last interval's particle nodal forces [N, gear-fixed] (scaled).
  const Eigen::Vector3d& last_particle_nodal_sum_n() const { return particle_sum_; }
  /// Modal force of DEM triangle loads (per triangle: force, moment about its centroid,
  /// gear-fixed, times `scale`), each triangle's load as one force at its centre of
  /// pressure (see (a) at the top): exact = mapped with the section-5 shape functions at
  /// that point (and its K station images); otherwise interpolated between the
  /// precomputed modal forces of unit forces at the triangle's vertices (barycentric).
  Eigen::VectorXd particle_modal_force(const std::vector<dem::Vec3>& f, const std::vector<dem::Vec3>& mom, double scale,
                                       bool exact);
  /// Elastic acceleration of the sensor node at the last interval end [m/s^2, gear-fixed axes].
  const Eigen::Vector3d& sensor_elastic_acceleration_m_per_s2() const { return sensor_accel_; }
  /// Peak since built of max |u| over the cavity nodes at each interval end [m].
  double cavity_displacement_peak_m() const { return cavity_u_peak_; }
  /// Peak over the run of max |u| over the cavity nodes of the part the DEM walls follow
  /// (t and theta_z, (d) above; all of it with full_walls; 0 when elastic_walls is off) and
  /// of the part they do not.
  double cavity_followed_peak_m() const { return followed_peak_; }
  double cavity_unfollowed_peak_m() const { return unfollowed_peak_; }
  /// Wall time spent outside the inner damper (mapping, modes) [s].
  double flexible_seconds() const { return seconds_; }

 private:
  bool two_way() const { return opt_.coupling == FlexibleCoupling::two_way; }
  Eigen::Vector3d centre_of_pressure(std::size_t t, const Eigen::Vector3d& f, const Eigen::Vector3d& mom) const;
  // Queues force f at point p of DEM triangle t for mapping (K stations in slice mode).
  void place_force(std::size_t t, const Eigen::Vector3d& p, const Eigen::Vector3d& f);
  // Maps the queued forces to nodal forces (section 5) and adds their modal force to p;
  // returns the sum of the nodal forces.
  Eigen::Vector3d flush_to_modes(Eigen::VectorXd& p);
  Eigen::VectorXd mesh_and_base_forces(const GearMotion& g) const;
  /// g with the wall's elastic acceleration of modal accelerations q_ddot (elastic_walls).
  GearMotion with_elastic_walls(const GearMotion& g, const Eigen::VectorXd& q_ddot) const;
  void record_cavity_displacement(const Eigen::VectorXd& q);
  /// full_walls: the DEM wall vertices from S q0 to S q1 over the interval h.
  void deform_walls(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double h);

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
  std::vector<std::vector<fem::ContactLoad>> per_fe_;  // contacts grouped per FE triangle
  std::vector<int> touched_;
  Eigen::MatrixXd vertex_modal_;       // modes x 9 T: unit forces x, y, z at each DEM triangle vertex
  Eigen::MatrixXd vertex_shapes_;      // full_walls: 3 V x modes, each DEM mesh vertex's displacement per modal coordinate
  double work_in_j_ = 0, dissipated_j_ = 0, seconds_ = 0, initial_energy_j_ = 0;
  DamperLoad correction_;
  Eigen::VectorXd q_, q_dot_, q_ddot_;  // two-way: from the gear state
  Eigen::Vector3d particle_sum_ = Eigen::Vector3d::Zero(), sensor_accel_ = Eigen::Vector3d::Zero();
  double cavity_u_ = 0, cavity_u_peak_ = 0, followed_peak_ = 0, unfollowed_peak_ = 0;
  Eigen::VectorXd p_part_prev_, q_ddot_start_;  // one-way: last interval's particle load, q'' at the start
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

/// The body's modes as the gear model's flexible driver (two-way): omega, zeta, hub
/// participation, and the modal force of a unit mesh force (0, -1) N at the pitch point
/// (inertial angle pressure_angle_rad, gear-fixed angle pressure_angle_rad - theta, spread
/// as in (b)). With the model's static correction (FlexibleBodyModel::rim_residual_compliance)
/// also its residual compliance along the line of action, u^T C_res(alpha - theta) u with
/// u = (0, -1) turned into the gear-fixed axes. Thread-safe; shares the model.
std::shared_ptr<const gear::FlexibleDriverModes> flexible_driver_modes(std::shared_ptr<const FlexibleBodyModel> model,
                                                                       double pressure_angle_rad);

}  // namespace pdrig::sim::coupling
