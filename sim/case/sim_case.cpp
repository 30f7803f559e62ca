#include "sim/case/sim_case.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <utility>

#include <omp.h>

#include "config/overrides.hpp"
#include "config/value_text.hpp"
#include "sim/case/anti_alias.hpp"
#include "sim/coupling/coupled_simulation.hpp"
#include "sim/coupling/dem_damper.hpp"
#include "sim/coupling/flexible_gear.hpp"
#include "sim/gear/gear_case.hpp"
#include "sim/gear/gear_response.hpp"
#include "sim/gear/sensor_record.hpp"

namespace pdrig::sim {

using config::ConfigError;

struct FlexibleBodyCache {
  std::once_flag built;
  std::shared_ptr<const coupling::FlexibleBodyModel> model;
};

namespace {

std::shared_ptr<const coupling::FlexibleBodyModel> flexible_model(const SimCase& c) {
  std::call_once(c.flexible_cache->built, [&c] {
    const auto spec = coupling::flexible_body_spec_from_params(
        config::Params::from_json(*c.flexible_body, c.file + ": flexible_body"), c.base_dir);
    c.flexible_cache->model = coupling::build_flexible_body_model(spec);
  });
  return c.flexible_cache->model;
}

std::string g6(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// `calibration`: {"description"?: text, "parameters": [{"key", "lower", "upper"}, ...]}.
std::vector<CalibrationBound> load_calibration(const config::Params& cal) {
  (void)cal.text_or("description", "");
  std::vector<CalibrationBound> out;
  for (const config::Params& p : cal.children("parameters")) {
    CalibrationBound b;
    b.key = p.text("key");
    b.where = p.where("key");
    b.where.resize(b.where.size() - 4);  // "...parameters[i].key" -> "...parameters[i]"
    if (b.key.empty()) throw ConfigError(p.where("key") + " = \"\": expected a key path, e.g. gear_pair.mesh_damping_ratio");
    b.lower = p.number("lower");
    b.upper = p.number("upper");
    if (!(b.lower < b.upper))
      throw ConfigError(b.where + " (" + b.key + "): lower " + g6(b.lower) + " >= upper " +
                        g6(b.upper) + ": bounds inverted or empty (expected lower < upper)");
    for (const auto& o : out)
      if (o.key == b.key) throw ConfigError(b.where + ": key " + b.key + " is listed twice (also " + o.where + ")");
    p.finish();
    out.push_back(std::move(b));
  }
  if (out.empty()) throw ConfigError(cal.where("parameters") + ": empty (list the parameters to fit, or drop calibration)");
  cal.finish();
  return out;
}

}  // namespace

double CaseOutput::duration_at(double speed_rpm) const {
  if (revolutions > 0) return std::round(revolutions * 60.0 / speed_rpm * sample_rate_hz) / sample_rate_hz;
  return duration_s;
}

double PointResult::duration_s() const {
  return sample_rate_hz > 0 && !sensors.empty() ? static_cast<double>(sensors.front().xyz.size() / 3) / sample_rate_hz
                                                : 0;
}

SimCase load_sim_case(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  SimCase c;
  c.file = file.string();
  c.base_dir = file.parent_path();
  c.overrides = overrides;
  {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw ConfigError(c.file + ": cannot open the simulation case");
    std::ostringstream ss;
    ss << in.rdbuf();
    c.text = ss.str();
  }
  nlohmann::json j = config::load_json_file(file);  // syntax errors with line and column
  config::apply_overrides(j, overrides, c.file);
  for (const auto& o : overrides) c.text += "\n--set " + o;
  config::Params root = config::Params::from_json(j, overrides.empty() ? c.file : c.file + " (with --set)");
  config::Params info = root.child("case");
  c.name = info.text("name");
  c.description = info.text_or("description", "");
  info.finish();

  config::Params o = root.child("output");
  c.output.sample_rate_hz = o.positive("sample_rate_hz");
  if (o.has("duration_s") == o.has("revolutions"))
    throw ConfigError(o.where("duration_s") + ": give exactly one of duration_s [s] and revolutions "
                      "(whole driver revolutions recorded; docs/model.md section 8 asks for whole revolutions)");
  if (o.has("duration_s")) c.output.duration_s = o.positive("duration_s");
  if (o.has("revolutions")) c.output.revolutions = o.number_in("revolutions", 0, 1e5, true);
  c.output.warmup_revolutions = o.number_in("warmup_revolutions", 0, 1e4);
  c.output.sensor_gear = o.choice("sensor_gear", {"driver", "driven"}) == "driver" ? 1 : 2;
  c.output.location = o.text_or("location", "gear centre (simulated)");
  c.output.anti_alias_oversampling = static_cast<int>(o.has("anti_alias_oversampling")
                                                          ? o.integer_in("anti_alias_oversampling", 1, 64)
                                                          : 1);
  c.output.energy_balance = o.flag_or("energy_balance", false);
  o.finish();

  config::Params runs = root.child("runs");
  c.speeds_rpm = runs.numbers("speeds_rpm");
  c.filling_rates = runs.numbers("filling_rates");
  runs.finish();

  if (root.has("damper")) {
    (void)root.optional_child("damper");  // validated per point by the DEM loader
    c.damper = j["damper"];
    config::Params cp = root.child("coupling");
    c.dem_steps_per_interval = static_cast<int>(cp.integer_in("dem_steps_per_interval", 1, 100000));
    c.cavity_length_m = cp.positive("cavity_length_m");
    c.damper_gear = cp.choice_or("damper_gear", {"driver", "driven"}, "driver") == "driver" ? 1 : 2;
    c.frozen_bed = cp.flag_or("frozen_bed", false);
    cp.finish();
    if (c.frozen_bed && !(c.output.warmup_revolutions > 0))
      throw ConfigError(c.file + ": coupling.frozen_bed = true: needs output.warmup_revolutions > 0 (the bed settles "
                        "through the warm-up and is glued where it lies at the record's start)");
  }
  if (root.has("flexible_body")) {
    (void)root.optional_child("flexible_body");  // validated by the body's loader, below
    c.flexible_body = j["flexible_body"];
    c.flexible_cache = std::make_shared<FlexibleBodyCache>();
    (void)coupling::flexible_body_spec_from_params(config::Params::from_json(*c.flexible_body, c.file + ": flexible_body"),
                                                   c.base_dir);
    if (c.damper_gear == 2)
      throw ConfigError(c.file + ": coupling.damper_gear = \"driven\": the flexible_body is the driver's FE body and "
                        "carries the damper's cavity; a damper in the driven gear needs a case without it "
                        "(--set flexible_body=null: rigid cavity walls)");
  }
  (void)root.optional_child("gear_pair");
  c.gear_pair = j["gear_pair"];
  if (!root.has("housing"))
    throw ConfigError(c.file + ": housing: required (the bearing seats between the bearings and ground and the "
                      "bearing-cap sensor; docs/sim-case.md, \"housing\")");
  (void)root.optional_child("housing");
  c.housing = j["housing"];
  if (auto cal = root.optional_child("calibration")) c.calibration = load_calibration(*cal);
  check_points(c, c.speeds_rpm, c.filling_rates, c.file + ": runs");
  // Validate the gear pair once, before anything runs.
  auto gp = gear::load_gear_pair(root.child("gear_pair"), c.speeds_rpm.at(0));
  c.bearing_cap_location = gear::load_housing(root.child("housing"), gp);
  c.driver_teeth = gp.geometry.driver_teeth;
  c.driven_teeth = gp.geometry.driven_teeth;
  root.finish();
  return c;
}

void check_points(const SimCase& c, const std::vector<double>& speeds, const std::vector<double>& fills,
                  const std::string& what) {
  if (speeds.empty()) throw ConfigError(what + ": no speeds");
  if (fills.empty()) throw ConfigError(what + ": no filling rates");
  for (double s : speeds)
    if (!(s > 0 && s < 1e5)) throw ConfigError(what + ": speed " + config::value_text(s) + " rpm: must be in (0, 1e5)");
  for (double f : fills) {
    if (!(f >= 0 && f <= 1)) throw ConfigError(what + ": filling rate " + config::value_text(f) + ": must be in [0, 1]");
    if (f > 0 && !c.damper)
      throw ConfigError(what + ": filling rate " + config::value_text(f) + ": the case " + c.file +
                        " has no \"damper\" object (particles need the DEM coupling); simulate the "
                        "no-particle baseline with fill 0");
  }
}

namespace {

// How the model is sampled for a point: at the output rate, or (output.anti_alias_oversampling
// N > 1) at N times it, from M samples before the first output instant to M after the last
// (the anti-alias filter's reach, anti_alias.hpp).
struct ModelSampling {
  double rate_hz = 0;
  double duration_s = 0;  ///< recorded by the model
  double warmup_s = 0;    ///< simulated before the model's first recorded sample
  std::optional<AntiAliasFilter> filter;
};

ModelSampling model_sampling(const SimCase& c, double rpm, double duration_s) {
  ModelSampling m;
  const int n = c.output.anti_alias_oversampling;
  const double warmup_s = c.output.warmup_revolutions * 60.0 / rpm;
  if (n <= 1) {
    m.rate_hz = c.output.sample_rate_hz;
    m.duration_s = duration_s;
    m.warmup_s = warmup_s;
    return m;
  }
  m.filter = design_anti_alias(n);
  m.rate_hz = n * c.output.sample_rate_hz;
  const double lead_s = m.filter->half_length() / m.rate_hz;
  if (lead_s > warmup_s)
    throw ConfigError(c.file + ": output.anti_alias_oversampling = " + std::to_string(n) + ": the filter needs " +
                      config::value_text(lead_s) + " s of warm-up before the first recorded sample, " +
                      "output.warmup_revolutions gives " + config::value_text(warmup_s) + " s at " +
                      config::value_text(rpm) + " rpm");
  m.duration_s = duration_s + 2 * lead_s;
  m.warmup_s = warmup_s - lead_s;
  return m;
}

// The recorded series at the output rate: unchanged for point samples, else decimated.
void to_output_rate(PointResult& r, const ModelSampling& m, double duration_s) {
  if (!m.filter) return;
  const auto n_out = static_cast<std::size_t>(std::llround(duration_s * r.sample_rate_hz));
  const AntiAliasFilter& f = *m.filter;
  for (gear::SensorSeries& s : r.sensors) s.xyz = decimate(s.xyz, 3, n_out, f);
  const std::pair<std::vector<double>*, std::size_t> series[] = {
      {&r.bearing_force_n, 6}, {&r.damper_force_n, 2}, {&r.damper_torque_n_m, 1}};  // (samples, components)
  for (const auto& [v, components] : series)
    if (!v->empty()) *v = decimate(*v, components, n_out, f);
}

// The recorded sensors and bearing forces of a run, each sensor described from the case
// (docs/sim-case.md, "Sensors of a simulated session").
void take_sensors(const SimCase& c, gear::SensorRecord&& rec, PointResult& r) {
  const auto& rows = gear::sensor_models();
  r.sensors = std::move(rec.series);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    gear::SensorSeries& s = r.sensors[k];
    if (rows[k].mount == gear::SensorMount::housing_sensor) {
      s.location = c.bearing_cap_location;
      const auto& ax = c.housing.at("sensor").at("axes");
      s.axis_mapping = "sensor axes as mounted, in model axes (x across, y along the line of action, z axial): x=" +
                       ax.at("x").dump() + ",y=" + ax.at("y").dump() + ",z=" + ax.at("z").dump();
    } else {
      s.location = c.output.location;
      s.axis_mapping = "x=across line of action,y=along line of action,z=axial";
    }
  }
  r.bearing_force_n = std::move(rec.bearing_force_n);
}

// The lumped gear pair alone (no particles, no FE body): the gear model's response.
void simulate_gear_only(const SimCase& c, const gear::GearPairModel& model, double rpm, const ModelSampling& m,
                        const PointProgress& progress, PointResult& r) {
  gear::GearResponseOptions ro;
  ro.sample_rate_hz = m.rate_hz;
  ro.duration_s = m.duration_s;
  // Point-sampled, the case's own value: the round trip through seconds is not exact, and
  // the point-sampled runs keep their bits.
  ro.warmup_revolutions = m.filter ? m.warmup_s * rpm / 60.0 : c.output.warmup_revolutions;
  ro.sensor_gear = c.output.sensor_gear;
  take_sensors(c, std::move(gear::simulate_gear_response(model, ro, progress).sensors), r);
}

// The coupling loop: the gear model with the DEM damper (phi > 0) and/or the FE body.
void simulate_coupled(const SimCase& c, gear::GearPairParams& gp, gear::GearPairModel& model, double rpm, double phi,
                      const ModelSampling& m, const PointProgress& progress, PointResult& r) {
  std::unique_ptr<coupling::DemDamper> dem;
  const int per_sample = std::max(1, static_cast<int>(std::lround(static_cast<double>(c.flexible_intervals_per_sample) /
                                                                  c.output.anti_alias_oversampling)));
  double interval_s = 1.0 / (m.rate_hz * per_sample);
  if (phi > 0) {
    // The DEM frame starts at the damper gear's nominal speed about +z (the driven gear
    // turns the other way at rpm z1 / z2).
    const double frame_rpm =
        c.damper_gear == 2 ? -rpm * static_cast<double>(gp.geometry.driver_teeth) / gp.geometry.driven_teeth : rpm;
    auto setup = coupling::make_dem_damper(*c.damper, c.file, c.base_dir, frame_rpm, phi, 1.0 / m.rate_hz,
                                           c.dem_steps_per_interval, c.cavity_length_m);
    interval_s = setup.coupling_interval_s;
    r.particles = setup.particles;
    r.n_full = setup.n_full;
    r.dem_dt_s = setup.dt_s;
    r.rayleigh_time_s = setup.rayleigh_time_s;
    r.stiffness_scale = setup.stiffness_scale;
    r.load_scale = setup.load_scale;
    dem = std::move(setup.damper);
  }
  coupling::FlexibleGear* flexible = nullptr;
  std::unique_ptr<coupling::DamperSubsystem> damper;
  if (c.flexible_body) {
    auto fg = coupling::make_flexible_gear(config::Params::from_json(*c.flexible_body, c.file + ": flexible_body"),
                                           c.base_dir, std::move(dem), interval_s, gp.geometry, flexible_model(c));
    flexible = fg.get();
    if (fg->coupling() == coupling::FlexibleCoupling::two_way)  // the modes ride in the gear ODE
      model.set_flexible_driver(
          coupling::flexible_driver_modes(flexible_model(c), gp.geometry.working_pressure_angle_rad()));
    damper = std::move(fg);
  } else {
    damper = std::move(dem);
  }
  r.coupling_interval_s = interval_s;
  coupling::CoupledOptions co;
  co.coupling_interval_s = interval_s;
  co.sample_rate_hz = m.rate_hz;
  co.duration_s = m.duration_s;
  co.warmup_s = m.warmup_s;
  co.sensor_gear = c.output.sensor_gear;
  co.freeze_bed = c.frozen_bed && phi > 0;
  r.frozen_bed = co.freeze_bed ? 1 : 0;
  auto cr = coupling::run_coupled(model, *damper, co, progress);
  take_sensors(c, std::move(cr.sensors), r);
  if (phi > 0) {
    r.damper_force_n = std::move(cr.damper_force_n);
    r.damper_torque_n_m = std::move(cr.damper_torque_n_m);
  }
  r.dissipated_j = cr.dissipated_j;
  r.work_on_gear_j = cr.work_on_gear_j;
  r.stored_change_j = cr.stored_change_j;
  if (c.output.energy_balance && cr.energy) {
    const coupling::CoupledEnergyBalance& e = *cr.energy;
    r.energy_balance = true;
    r.energy_walls_work_j = e.walls_work_j;
    r.energy_elastic_walls_work_j = e.elastic_walls_work_j;
    r.energy_gravity_work_j = e.gravity_work_j;
    r.energy_frame_body_work_j = e.frame_body_work_j;
    r.energy_dissipated_normal_j = e.dissipated_normal_j;
    r.energy_dissipated_friction_j = e.dissipated_friction_j;
    r.energy_dissipated_rolling_j = e.dissipated_rolling_j;
    r.energy_frame_kinetic_change_j = e.frame_kinetic_change_j;
    r.energy_inertial_kinetic_change_j = e.inertial_kinetic_change_j;
    r.energy_elastic_change_j = e.elastic_change_j;
    r.energy_frame_residual_j = e.frame_residual_j;
    r.energy_inertial_residual_j = e.inertial_residual_j;
    r.energy_coupling_excess_j = e.coupling_excess_j;
  }
  if (cr.wall_gamma) {
    const coupling::WallGamma& g = *cr.wall_gamma;
    r.wall_gamma = true;
    r.gamma_radial_rms = g.gamma_radial_rms();
    r.gamma_tangential_rms = g.gamma_tangential_rms();
    r.gamma_axial_rms = g.gamma_axial_rms();
    r.gamma_radial_peak = g.gamma_radial_peak();
    r.gamma_tangential_peak = g.gamma_tangential_peak();
    r.gamma_axial_peak = g.gamma_axial_peak();
    r.gamma_field_m_per_s2 = g.field_m_per_s2;
    r.gamma_centrifugal_m_per_s2 = g.centrifugal_m_per_s2;
    r.gamma_gravity_m_per_s2 = g.gravity_m_per_s2;
    r.gamma_friction = g.friction;
    r.gamma_radius_m = g.radius_m;
  }
  r.wall_time_gear_s = cr.gear_seconds;
  r.wall_time_dem_s = cr.damper_seconds;
  if (flexible) {
    r.flexible = true;
    r.wall_time_flexible_s = flexible->flexible_seconds();
    r.wall_time_dem_s -= r.wall_time_flexible_s;  // damper_seconds covered both
    r.cavity_displacement_peak_m = flexible->cavity_displacement_peak_m();
    r.cavity_followed_peak_m = flexible->cavity_followed_peak_m();
    r.cavity_unfollowed_peak_m = flexible->cavity_unfollowed_peak_m();
    r.modal_dissipated_j = flexible->modal_dissipated_j();
    r.body_mass_kg = flexible->model().body_mass_kg;
    r.body_inertia_kg_m2 = flexible->model().body_inertia_kg_m2;
    r.driver_mass_kg = gp.driver.mass_kg;
    r.driver_inertia_kg_m2 = gp.driver.inertia_kg_m2;
    r.hub_attachment_mass_kg = flexible->model().spec.hub_attachment_mass_kg;
    r.hub_attachment_inertia_kg_m2 = flexible->model().spec.hub_attachment_inertia_kg_m2;
  }
}

}  // namespace

PointResult simulate_point(const SimCase& c, double rpm, double phi, int threads, const PointProgress& progress) {
  if (threads > 0) omp_set_num_threads(threads);
  const auto wall0 = std::chrono::steady_clock::now();
  auto gp = gear::load_gear_pair(config::Params::from_json(c.gear_pair, c.file + ": gear_pair"), rpm);
  (void)gear::load_housing(config::Params::from_json(c.housing, c.file + ": housing"), gp);
  gp.damper_gear = c.damper_gear;
  gear::GearPairModel model(gp);
  PointResult r;
  r.speed_rpm = rpm;
  r.filling_rate = phi;
  r.sample_rate_hz = c.output.sample_rate_hz;
  r.anti_alias_oversampling = c.output.anti_alias_oversampling;
  const double duration = c.output.duration_at(rpm);
  const ModelSampling m = model_sampling(c, rpm, duration);
  if (phi == 0 && !c.flexible_body) simulate_gear_only(c, model, rpm, m, progress, r);
  else simulate_coupled(c, gp, model, rpm, phi, m, progress, r);
  to_output_rate(r, m, duration);
  if (m.filter) r.energy_window_s = m.duration_s;
  r.wall_time_total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace pdrig::sim
