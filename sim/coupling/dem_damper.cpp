#include "sim/coupling/dem_damper.hpp"

#include <cmath>
#include <stdexcept>

#include "config/params.hpp"
#include "config/value_text.hpp"
#include "sim/dem/scenario.hpp"

namespace pdrig::sim::coupling {

DemDamper::DemDamper(std::unique_ptr<dem::Engine> engine, double load_scale)
    : engine_(std::move(engine)), scale_(load_scale) {
  if (!(scale_ > 0)) throw std::invalid_argument("DEM damper: load scale " + config::value_text(scale_) + ": must be > 0");
}

DamperLoad DemDamper::advance(const GearMotion& s, const GearMotion& e) {
  const double dtc = e.t_s - s.t_s;
  const long long n = std::llround(dtc / engine_->dt_s());
  if (n < 1) throw std::invalid_argument("DEM damper: coupling interval " + config::value_text(dtc) + " s is shorter than one DEM step (" +
                                config::value_text(engine_->dt_s()) + " s)");
  dem::FrameMotion f = engine_->frame();
  f.kind = dem::FrameKind::co_rotating;
  f.prescribed = true;
  f.speed_rad_per_s = 0.5 * (s.speed_rad_per_s + e.speed_rad_per_s);
  // The elastic wall motion (gear-fixed, interval mean) adds to the rigid one: its
  // angular part to the Euler force, its point acceleration (turned into the inertial
  // axes at the mid angle) to the axis origin's.
  const Eigen::Vector3d ae = 0.5 * (s.wall_elastic_acceleration_m_per_s2 + e.wall_elastic_acceleration_m_per_s2);
  f.angular_acceleration_rad_per_s2 = (e.speed_rad_per_s - s.speed_rad_per_s) / dtc +
                                      0.5 * (s.wall_elastic_angular_acceleration_rad_per_s2 +
                                             e.wall_elastic_angular_acceleration_rad_per_s2);
  f.angle_rad = s.angle_rad;
  f.since_s = engine_->time_s();
  const double thm = 0.5 * (s.angle_rad + e.angle_rad);
  const Eigen::Vector2d a = 0.5 * (s.centre_acceleration_m_per_s2 + e.centre_acceleration_m_per_s2) +
                            Eigen::Vector2d(std::cos(thm) * ae.x() - std::sin(thm) * ae.y(),
                                            std::sin(thm) * ae.x() + std::cos(thm) * ae.y());
  f.origin_acceleration_m_per_s2 = dem::Vec3(a.x(), a.y(), ae.z());

  dem::Vec3 force, moment;
  double per = 1;  // what the sums are divided by: the steps they add, 1 for the frozen bed's means
  if (frozen_) {
    // No DEM step: the glued bed's load at the interval's mid angle, riding the gear's
    // rigid motion (the FE body's elastic part left out), without the Euler terms: the
    // bed's moment of inertia, fed back explicitly, is unstable (frozen_bed.hpp).
    dem::WallLoads& fl = frozen_load_;
    const Eigen::Vector2d a_rigid = 0.5 * (s.centre_acceleration_m_per_s2 + e.centre_acceleration_m_per_s2);
    frozen_->load(thm, f.speed_rad_per_s, 0.0, dem::Vec3(a_rigid.x(), a_rigid.y(), 0.0), keep_triangles_, fl);
    force = fl.total_force_n;
    moment = fl.total_moment_nm;
    if (keep_triangles_) {
      tri_force_ = fl.force_n;
      tri_moment_ = fl.moment_nm;
    }
  } else {
    engine_->update_frame(f);
    // One step(n) call: the engine sums each step's wall loads itself (in step order, the
    // same sums as n single steps), which keeps its fused kick-drift across the interval.
    engine_->keep_wall_load_sums(true, keep_triangles_);
    engine_->step(n);
    const dem::WallLoads& sums = engine_->wall_load_sums();
    force = sums.total_force_n;
    moment = sums.total_moment_nm;
    per = static_cast<double>(n);
    if (keep_triangles_) {
      tri_force_.resize(sums.force_n.size());
      tri_moment_.resize(sums.moment_nm.size());
      for (std::size_t t = 0; t < tri_force_.size(); ++t) {
        tri_force_[t] = sums.force_n[t] / per;
        tri_moment_[t] = sums.moment_nm[t] / per;
      }
    }
  }
  double torque = moment.z();
  mean_force_ = force / per;
  force *= scale_ / per;
  torque *= scale_ / per;
  moment *= scale_ / per;
  // Frame axes -> inertial axes at the interval's mid angle.
  const double th = 0.5 * (s.angle_rad + e.angle_rad);
  DamperLoad load;
  load.force_n = {std::cos(th) * force.x() - std::sin(th) * force.y(),
                  std::sin(th) * force.x() + std::cos(th) * force.y()};
  load.torque_n_m = torque;
  load.axial_tilt = {force.z(), std::cos(th) * moment.x() - std::sin(th) * moment.y(),
                     std::sin(th) * moment.x() + std::cos(th) * moment.y()};
  return load;
}

void DemDamper::measure_wall_gamma(double nominal_speed_rad_per_s, double friction) {
  gamma_.emplace(engine_->walls(), engine_->frame().axis_origin_m, nominal_speed_rad_per_s,
                 engine_->options().gravity_m_per_s2, friction);
}

void DemDamper::sample_wall_acceleration(const GearMotion& now, const Eigen::VectorXd* vertex_elastic_m_per_s2) {
  if (gamma_) gamma_->add(now, vertex_elastic_m_per_s2);
}

std::optional<WallGamma> DemDamper::wall_gamma() const { return gamma_ ? gamma_->result() : std::nullopt; }

// Energies in the co-rotating frame (relative kinetic + elastic), scaled like the load.
// prepare(): the engine evaluates the forces of its initial state if asked before its first
// step (a no-op once it has stepped).
double DemDamper::stored_energy_j() const {
  engine_->prepare();
  const dem::Energies e = engine_->energies();
  return scale_ * (frozen_ ? e.elastic_j : e.mechanical_j());  // a glued bed is at rest in the frame
}

void DemDamper::freeze_bed() {
  engine_->prepare();
  if (!frozen_) frozen_.emplace(*engine_);
}

double DemDamper::dissipated_j() const {
  engine_->prepare();
  return scale_ * engine_->energies().dissipated_total_j();
}

std::optional<DamperEnergyState> DemDamper::energy_state(const GearMotion& now) const {
  engine_->prepare();
  const dem::Energies e = engine_->energies();
  const dem::Engine& eng = *engine_;
  const dem::FrameMotion& f = eng.frame();
  // The frame's angle and speed as the engine integrates them (the relative velocities are
  // relative to that frame); the gear centre's velocity turned into the frame's axes.
  // A glued bed takes no steps, so the engine's frame stands still: the gear's own angle.
  const double w = frozen_ ? now.speed_rad_per_s : f.speed_rad_per_s;
  const double th = frozen_ ? now.angle_rad
                            : f.prescribed ? f.angle_rad + w * (eng.time_s() - f.since_s) : w * eng.time_s();
  const double c = std::cos(th), s = std::sin(th);
  const Eigen::Vector2d& vc = now.centre_velocity_m_per_s;
  const dem::Vec3 v_origin(c * vc.x() + s * vc.y(), -s * vc.x() + c * vc.y(), 0.0);
  double kinetic = 0, mass = 0;
  dem::Vec3 moment = dem::Vec3::Zero();  // sum m r, frame axes, from the axis origin
  for (std::size_t i = 0; i < eng.size(); ++i) {
    const double m = eng.mass_kg(i), rad = eng.radius(i);
    const dem::Vec3 r = eng.position(i) - f.axis_origin_m;
    const dem::Vec3 v_rel = frozen_ ? dem::Vec3::Zero() : eng.velocity(i);
    const dem::Vec3 v = v_rel + dem::Vec3(-w * r.y(), w * r.x(), 0.0) + v_origin;
    const dem::Vec3 spin = (frozen_ ? dem::Vec3::Zero() : eng.omega(i)) + dem::Vec3(0.0, 0.0, w);
    kinetic += 0.5 * m * v.squaredNorm() + 0.5 * 0.4 * m * rad * rad * spin.squaredNorm();  // I = 2/5 m R^2
    mass += m;
    moment += m * r;
  }
  // Centre of mass, inertial: gear centre + R(theta) r_cm (the axis origin rides on the
  // centre); along a periodic axis only the in-plane part (gravity lies in the plane).
  const dem::Vec3 r_cm = mass > 0 ? dem::Vec3(moment / mass) : dem::Vec3::Zero();
  const dem::Vec3& o = f.axis_origin_m;
  const dem::Vec3 x_cm(now.centre_m.x() + o.x() + c * r_cm.x() - s * r_cm.y(),
                       now.centre_m.y() + o.y() + s * r_cm.x() + c * r_cm.y(),
                       eng.options().periodic_z ? 0.0 : o.z() + r_cm.z());
  const dem::Vec3 g = eng.options().gravity_m_per_s2;
  DamperEnergyState out;
  out.dissipated_normal_j = scale_ * e.dissipated_normal_j;
  out.dissipated_friction_j = scale_ * e.dissipated_friction_j;
  out.dissipated_rolling_j = scale_ * e.dissipated_rolling_j;
  out.frame_body_work_j = scale_ * e.body_work_j;
  out.frame_wall_work_j = scale_ * e.wall_work_j;  // the walls' own motion in the frame (elastic), else 0
  out.frame_kinetic_j = frozen_ ? 0.0 : scale_ * (e.kinetic_translational_j + e.kinetic_rotational_j);
  out.elastic_j = scale_ * e.elastic_j;
  out.inertial_kinetic_j = scale_ * kinetic;
  out.gravity_potential_j = -scale_ * mass * g.dot(x_cm);
  return out;
}

DemDamperSetup make_dem_damper(const nlohmann::json& damper, const std::string& origin,
                               const std::filesystem::path& base_dir, double speed_rpm,
                               std::optional<double> filling_rate, double output_period_s, int steps,
                               double cavity_length_m) {
  if (!damper.is_object()) throw config::ConfigError(origin + ": damper: expected an object");
  for (const char* owned : {"frame", "vibration", "initial_velocity", "duration_s", "output_interval_s", "vtk_interval_s"})
    if (damper.contains(owned))
      throw config::ConfigError(origin + ": damper." + owned + ": set by the coupling; remove it");
  if (filling_rate) {
    if (!damper.contains("particles") || damper["particles"].value("source", "") != "fill")
      throw config::ConfigError(origin + ": damper.particles: must be a \"fill\" (the run sets its filling rate)");
    if (!(*filling_rate > 0 && *filling_rate <= 1))
      throw config::ConfigError(origin + ": filling rate " + config::value_text(*filling_rate) + ": must be in (0, 1]");
  }
  if (steps < 1) throw config::ConfigError(origin + ": coupling.dem_steps_per_interval: must be >= 1");

  nlohmann::json j = damper;
  if (filling_rate) j["particles"]["filling_rate"] = *filling_rate;
  j["frame"] = {{"kind", "co_rotating"}, {"speed_rpm", speed_rpm}, {"axis_origin_m", {0, 0, 0}}};
  j["initial_velocity"] = "rest";
  j["duration_s"] = 1.0;
  j["output_interval_s"] = 1.0;
  j["vtk_interval_s"] = 0.0;
  const std::string where = origin + ": damper";
  dem::Scenario probe = dem::load_scenario(config::Params::from_json(j, where), base_dir);
  const double dt_nominal = probe.engine->dt_s();
  const double per_interval = steps * dt_nominal;
  const long long intervals = std::max<long long>(1, static_cast<long long>(std::ceil(output_period_s / per_interval - 1e-9)));
  const double dt = output_period_s / (static_cast<double>(intervals) * steps);
  j["time_step"] = {{"dt_s", dt}};
  dem::Scenario s = dem::load_scenario(config::Params::from_json(j, where), base_dir);

  DemDamperSetup out;
  out.dt_s = dt;
  out.coupling_interval_s = dt * steps;
  out.rayleigh_time_s = s.rayleigh_time_s;
  out.stiffness_scale = s.stiffness_scale;
  out.particles = static_cast<long long>(s.engine->size());
  out.n_full = s.n_full;
  const auto& eo = s.engine->options();
  const double modelled = eo.periodic_z ? eo.z_hi_m - eo.z_lo_m : cavity_length_m;
  if (!(cavity_length_m > 0) || modelled > cavity_length_m * (1 + 1e-9))
    throw config::ConfigError(origin + ": coupling.cavity_length_m = " + config::value_text(cavity_length_m) +
                              ": must be > 0 and at least the modelled slice (" + config::value_text(modelled) + " m)");
  out.load_scale = cavity_length_m / modelled;
  // The particle-wall sliding friction (a pair without coefficients is the engine's error,
  // at its first step, naming the pair).
  const dem::MaterialTable& mt = s.engine->materials();
  const int pm = mt.index(j["particles"]["material"].get<std::string>()), wm = mt.index(j["walls"]["material"].get<std::string>());
  out.wall_friction = mt.has_pair(pm, wm) ? mt.pair(pm, wm).sliding_friction : 0.0;
  out.damper = std::make_unique<DemDamper>(std::move(s.engine), out.load_scale);
  out.damper->measure_wall_gamma(std::abs(speed_rpm) * 2 * M_PI / 60, out.wall_friction);
  return out;
}

}  // namespace pdrig::sim::coupling
