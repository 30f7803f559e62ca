#pragma once
// A simulation case (docs/sim-case.md) loaded once and validated before anything runs,
// and the simulation of one point of it (one driver speed, one filling rate): the gear
// pair alone at filling rate 0, the gear pair coupled with the DEM damper otherwise.
// `pdrig sim` runs the case's points one after another; `pdrig sweep` runs them in
// parallel (threads and MPI ranks). Both write the PointResults with the same session
// writer (app/sim_session), so a sweep's file is the same as a sim's. Units: SI, speeds
// in rpm and filling rates as fractions at the interface (bench units).
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/params.hpp"
#include "sim/gear/sensor_series.hpp"

namespace pdrig::sim {

/// What is recorded per run (the "output" object).
struct CaseOutput {
  double sample_rate_hz = 0;
  double duration_s = 0;              ///< fixed duration, or 0 when `revolutions` is set
  double revolutions = 0;             ///< whole driver revolutions recorded (speed dependent duration)
  double warmup_revolutions = 0;
  int sensor_gear = 1;                ///< 1 driver, 2 driven
  std::string location;
  /// N > 1: the model is sampled at N x sample_rate_hz and every recorded series
  /// anti-alias filtered down to sample_rate_hz (anti_alias.hpp); 1: point samples.
  int anti_alias_oversampling = 1;
  /// Write the particles' closed energy balance per run (PointResult::energy_*; off by
  /// default, which keeps the sessions of existing cases as they were).
  bool energy_balance = false;
  /// Recorded duration at a driver speed: duration_s, or `revolutions` revolutions
  /// rounded to whole samples.
  double duration_at(double speed_rpm) const;
};

/// One entry of the case's optional `calibration.parameters` list (docs/calibrate.md):
/// a number of the case to fit by `pdrig calibrate`, at a `--set` key path, with bounds in
/// the key's own unit. The simulator ignores it; `where` names the entry in errors.
struct CalibrationBound {
  std::string key;
  double lower = 0, upper = 0;
  std::string where;  ///< e.g. "case.json: calibration.parameters[1]"
};

struct SimCase {
  std::string file;                   ///< as given (names the case in errors and metadata)
  std::filesystem::path base_dir;     ///< relative files in the case resolve here
  std::string name, description;
  std::string text;                   ///< the case file's bytes and the overrides (a sweep's point store keys on them)
  std::vector<std::string> overrides; ///< --set key.path=value, applied in order
  nlohmann::json gear_pair;           ///< re-read per point (Params are not thread-safe)
  nlohmann::json housing;             ///< bearing seats and the bearing-cap sensor (re-read per point)
  std::string bearing_cap_location;   ///< housing.sensor.location
  std::optional<nlohmann::json> damper;   ///< DEM scenario of the damper, when the case has one
  /// Finite-element driver body in the loop (docs/flexible-body.md), when the case has one.
  std::optional<nlohmann::json> flexible_body;
  /// Coupling intervals per output sample for runs without particles but with the body.
  int flexible_intervals_per_sample = 8;
  int dem_steps_per_interval = 0;
  double cavity_length_m = 0;
  /// coupling.damper_gear: the gear whose lightening hole holds the damper, 1 driver
  /// (default), 2 driven; the DEM runs in that gear's co-rotating frame.
  int damper_gear = 1;
  /// coupling.frozen_bed: the mechanism control of docs/study.md; the bed settles through
  /// the warm-up, then is glued (sim/coupling/frozen_bed.hpp).
  bool frozen_bed = false;
  CaseOutput output;
  std::vector<double> speeds_rpm, filling_rates;
  int driver_teeth = 0, driven_teeth = 0;
  /// `calibration.parameters` (structure checked here: key text, lower < upper; that the
  /// key holds a number and the bounds contain it is checked by pdrig calibrate).
  std::vector<CalibrationBound> calibration;
  /// The body's modal model, built on first use and shared by every point (and thread).
  std::shared_ptr<struct FlexibleBodyCache> flexible_cache;
};

/// Loads and validates a case, after applying `overrides` ("key.path=value", see
/// config/overrides.hpp): unknown keys, bad values and filling rates > 0 without a
/// damper are ConfigErrors naming the file and key.
SimCase load_sim_case(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// Throws ConfigError when a run list entry is out of range (speed <= 0, fill outside
/// [0, 1], a fill > 0 without a damper); `what` names the source (file or option).
void check_points(const SimCase& c, const std::vector<double>& speeds_rpm,
                  const std::vector<double>& filling_rates, const std::string& what);

/// The simulated response of one point, and the damper figures for the metadata.
struct PointResult {
  double speed_rpm = 0, filling_rate = 0;
  double sample_rate_hz = 0;
  /// The simulated sensors in session order (sim/gear/sensor_record.cpp: sim-bearing-cap,
  /// sim-gear-centre), each with its location and axis mapping from the case.
  std::vector<gear::SensorSeries> sensors;
  std::vector<double> bearing_force_n;        ///< on the housings [N]: driver x, y, z, driven x, y, z per sample
  std::vector<double> damper_force_n;         ///< x, y interleaved, per sample
  std::vector<double> damper_torque_n_m;
  double dissipated_j = 0, work_on_gear_j = 0, stored_change_j = 0;
  long long particles = 0, n_full = 0;
  double dem_dt_s = 0, rayleigh_time_s = 0, stiffness_scale = 1, coupling_interval_s = 0, load_scale = 1;
  int frozen_bed = 0;                         ///< 1: the bed was glued at the record's start (coupling.frozen_bed)
  int anti_alias_oversampling = 1;            ///< the case's output.anti_alias_oversampling
  double wall_time_gear_s = 0, wall_time_dem_s = 0, wall_time_total_s = 0;
  // With a flexible body (docs/flexible-body.md): its share of the wall time, peak elastic
  // displacement of the cavity wall (all of it; the part the DEM walls follow; the part
  // they do not), energy its modal damping dissipated.
  bool flexible = false;
  double wall_time_flexible_s = 0, cavity_displacement_peak_m = 0, modal_dissipated_j = 0;
  double cavity_followed_peak_m = 0, cavity_unfollowed_peak_m = 0;
  /// The FE body's rigid mass and inertia about the gear axis, the parts stated to move
  /// rigidly with its hub (flexible_body.hub_attachment), and the lumped driver's: the last
  /// should equal the first two together (the lumped driver is the hub of that same gear).
  double body_mass_kg = 0, body_inertia_kg_m2 = 0, driver_mass_kg = 0, driver_inertia_kg_m2 = 0;
  double hub_attachment_mass_kg = 0, hub_attachment_inertia_kg_m2 = 0;
  /// With anti_alias_oversampling > 1: the stretch the model recorded and the energy figures
  /// cover [s], the output's duration plus the filter's reach at both ends; else 0.
  double energy_window_s = 0;
  /// With output.energy_balance and particles: the particles' energy balance over the
  /// stretch the energy figures cover, load scale applied [J] (coupling::CoupledEnergyBalance).
  bool energy_balance = false;
  double energy_walls_work_j = 0, energy_elastic_walls_work_j = 0, energy_gravity_work_j = 0, energy_frame_body_work_j = 0;
  double energy_dissipated_normal_j = 0, energy_dissipated_friction_j = 0, energy_dissipated_rolling_j = 0;
  double energy_frame_kinetic_change_j = 0, energy_inertial_kinetic_change_j = 0, energy_elastic_change_j = 0;
  double energy_frame_residual_j = 0, energy_inertial_residual_j = 0, energy_coupling_excess_j = 0;
  /// Runs with particles: Gamma by component from the cavity wall over the stretch the model
  /// recorded (sim/coupling/wall_gamma.hpp; docs/sim-case.md, "Gamma by component"): RMS and
  /// peak of the wall's radial, tangential and axial vibration acceleration over the field
  /// (friction x the field for the tangential one), and the reference values used.
  bool wall_gamma = false;
  double gamma_radial_rms = 0, gamma_tangential_rms = 0, gamma_axial_rms = 0;
  double gamma_radial_peak = 0, gamma_tangential_peak = 0, gamma_axial_peak = 0;
  double gamma_field_m_per_s2 = 0, gamma_centrifugal_m_per_s2 = 0, gamma_gravity_m_per_s2 = 0;
  double gamma_friction = 0, gamma_radius_m = 0;
  double duration_s() const;
  /// The series of sensor `id` (config/sim_sensors.hpp); throws std::out_of_range without it.
  const gear::SensorSeries& sensor(std::string_view id) const { return gear::series_of(sensors, id); }
  /// Mean power dissipated by the damper over the stretch its energy figures cover [W].
  double dissipated_power_w() const {
    const double window = energy_window_s > 0 ? energy_window_s : duration_s();
    return window > 0 ? dissipated_j / window : 0;
  }
};

/// progress(simulated_s, recorded_total_s), called from the simulating thread.
using PointProgress = std::function<void(double, double)>;

/// Simulates one point. `threads` > 0 sets the DEM's OpenMP threads for this call's
/// thread (0: the OpenMP default, OMP_NUM_THREADS).
PointResult simulate_point(const SimCase& c, double speed_rpm, double filling_rate, int threads = 0,
                           const PointProgress& progress = {});

}  // namespace pdrig::sim
