#pragma once
// The particle damper as a DamperSubsystem: the DEM engine (sim/dem) integrates the
// particles in the damper gear's co-rotating frame, driven by the gear model's motion
// (docs/model.md section 7, steps 1-3): per coupling interval the frame turns at the
// interval's mean speed with its angular acceleration (Euler force) and its axis
// origin accelerates with the gear centre (inertial acceleration, held at the interval
// mean); the mean force and moment of the particles on the cavity walls, turned into
// the inertial axes, are the damper load on the gear. The walls stay rigid in shape; the
// rigid part of their elastic motion (GearMotion::wall_elastic_*, set by FlexibleGear) adds
// to the frame's origin and angular acceleration. freeze_bed() glues the bed (frozen_bed.hpp):
// the mechanism control "added mass only".
//
// The damper is described by a DEM scenario object (docs/dem-config.md) without
// `frame`, `vibration`, `initial_velocity`, `duration_s` and `output_interval_s`,
// which the coupling owns; its particles must be a `fill`, whose filling rate the run
// sets. The gear axis is z through the origin.

#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "sim/coupling/damper_subsystem.hpp"
#include "sim/coupling/frozen_bed.hpp"
#include "sim/coupling/wall_gamma_meter.hpp"
#include "sim/dem/engine.hpp"

namespace pdrig::sim::coupling {

class DemDamper final : public DamperSubsystem {
 public:
  /// load_scale multiplies the particles' load (and energies): the number of slices a
  /// periodic axial slice stands for (cavity length / slice length), 1 for a whole damper.
  DemDamper(std::unique_ptr<dem::Engine> engine, double load_scale);
  DamperLoad advance(const GearMotion& start, const GearMotion& end) override;
  double stored_energy_j() const override;
  double dissipated_j() const override;
  /// The engine's books and state; the inertial terms from the frame's angle and speed of
  /// the last interval and now's gear-centre position and velocity.
  std::optional<DamperEnergyState> energy_state(const GearMotion& now) const override;
  double load_scale() const { return scale_; }

  /// Gamma by component of the cavity walls (wall_gamma.hpp): from the engine's walls and
  /// frame axis origin, nominal speed omega_n [rad/s] and the particle-wall friction mu;
  /// until it is called, sample_wall_acceleration() does nothing.
  void measure_wall_gamma(double nominal_speed_rad_per_s, double friction);
  /// The walls move rigidly with `now` (its wall_elastic_* included).
  void sample_wall_acceleration(const GearMotion& now) override { sample_wall_acceleration(now, nullptr); }
  /// Deforming walls: also each vertex's elastic acceleration (WallGammaMeter::add).
  void sample_wall_acceleration(const GearMotion& now, const Eigen::VectorXd* vertex_elastic_m_per_s2);
  std::optional<WallGamma> wall_gamma() const override;

  /// Glues the bed where it lies now (frozen_bed.hpp): from the next advance() on, no DEM
  /// step is taken and the load is the glued bed's reaction to the gear's rigid motion, its
  /// moment of inertia left out (the Euler terms: frozen_bed.hpp); the energy figures hold
  /// the bed at rest in the frame. Idempotent.
  void freeze_bed() override;
  bool frozen() const { return frozen_.has_value(); }
  const FrozenBed* frozen_bed() const { return frozen_ ? &*frozen_ : nullptr; }

  dem::Engine& engine() { return *engine_; }
  const dem::Engine& engine() const { return *engine_; }
  std::size_t particles() const { return engine_->size(); }

  /// Per-triangle loads for a flexible body (FlexibleGear): when on, each advance() also
  /// averages the engine's per-step triangle loads (WallLoads::force_n, moment_nm about the
  /// triangle centroid) over the interval; O(triangles) per DEM step. Frame axes (= the
  /// gear-fixed axes of the co-rotating frame), NOT scaled by load_scale.
  void keep_triangle_loads(bool on) { keep_triangles_ = on; }
  const std::vector<dem::Vec3>& mean_triangle_force_n() const { return tri_force_; }
  const std::vector<dem::Vec3>& mean_triangle_moment_nm() const { return tri_moment_; }
  /// Mean resultant of the last interval in the frame axes, not scaled.
  const dem::Vec3& mean_force_frame_n() const { return mean_force_; }

 private:
  std::unique_ptr<dem::Engine> engine_;
  double scale_ = 1;
  bool keep_triangles_ = false;
  std::vector<dem::Vec3> tri_force_, tri_moment_;
  dem::Vec3 mean_force_ = dem::Vec3::Zero();
  std::optional<WallGammaMeter> gamma_;
  std::optional<FrozenBed> frozen_;
  dem::WallLoads frozen_load_;
};

struct DemDamperSetup {
  std::unique_ptr<DemDamper> damper;
  double coupling_interval_s = 0;   ///< dem_steps_per_interval x dt
  double dt_s = 0;                  ///< DEM step, fitted so intervals tile the output period
  double rayleigh_time_s = 0;
  double stiffness_scale = 1;
  long long particles = 0;
  long long n_full = 0;
  double load_scale = 1;            ///< slices represented (cavity length / slice length)
  double wall_friction = 0;         ///< sliding friction of the particles' material on the walls'
};

/// Builds the damper for one run. The DEM step is the scenario's step shortened (by
/// less than one part in dem_steps_per_interval * steps-per-sample) so that a whole
/// number of coupling intervals fills each output period. speed_rpm: the damper gear's
/// nominal speed about +z, where the frame starts (negative for the driven gear, which
/// turns the other way; GearMotion top comment). `origin` names the case in
/// errors; relative file names resolve against `base_dir`.
/// cavity_length_m: the full damper's length; with a periodic slice (periodic_z_m) the
/// load is scaled by cavity_length_m / slice length, otherwise it must equal the walls'
/// length (scale 1).
/// filling_rate: the run's fill (the particles must be a `fill`); nullopt keeps the
/// scenario's particles as given (any source: `pdrig bed-response` without --fill).
/// The damper measures its walls' Gamma (measure_wall_gamma) at |speed_rpm| with the
/// particle-wall sliding friction.
DemDamperSetup make_dem_damper(const nlohmann::json& damper, const std::string& origin,
                               const std::filesystem::path& base_dir, double speed_rpm,
                               std::optional<double> filling_rate, double output_period_s, int dem_steps_per_interval,
                               double cavity_length_m);

}  // namespace pdrig::sim::coupling
