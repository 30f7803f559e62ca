#include "sim/gear/gear_case.hpp"

#include <cmath>

namespace pdrig::sim::gear {

namespace {

GearBody load_body(const config::Params& p) {
  GearBody b;
  b.mass_kg = p.positive("mass_kg");
  b.inertia_kg_m2 = p.positive("inertia_kg_m2");
  b.bearing_stiffness_n_per_m = p.positive("bearing_stiffness_n_per_m");
  const double zeta = p.number_in("bearing_damping_ratio", 0, 1);
  b.bearing_damping_n_s_per_m = 2 * zeta * std::sqrt(b.bearing_stiffness_n_per_m * b.mass_kg);
  p.finish();
  return b;
}

// Three numbers [x, y, z] in [lo, hi] (lo excluded when lo_open).
Eigen::Vector3d vector3(const config::Params& p, const char* key, double lo, double hi, bool lo_open = false) {
  const std::vector<double> v = p.numbers(key);
  if (v.size() != 3)
    throw config::ConfigError(p.where(key) + ": expected 3 values [x, y, z], got " + std::to_string(v.size()));
  for (double x : v)
    if (!(std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi))
      throw config::ConfigError(p.where(key) + " = " + std::to_string(x) + ": each value must be in " +
                                (lo_open ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return {v[0], v[1], v[2]};
}

LumpedHousing load_one_housing(const config::Params& p) {
  LumpedHousing h;
  h.present = true;
  h.mass_kg = p.positive("mass_kg");
  h.stiffness_n_per_m = vector3(p, "stiffness_n_per_m", 0, 1e14, true);
  const Eigen::Vector3d zeta = vector3(p, "damping_ratio", 0, 1);
  for (int d = 0; d < 3; ++d) h.damping_n_s_per_m[d] = 2 * zeta[d] * std::sqrt(h.stiffness_n_per_m[d] * h.mass_kg);
  h.tilt_inertia_kg_m2 = p.positive("tilt_inertia_kg_m2");
  h.tilt_stiffness_n_m_per_rad = p.positive("tilt_stiffness_n_m_per_rad");
  h.tilt_damping_n_m_s_per_rad =
      2 * p.number_in("tilt_damping_ratio", 0, 1) * std::sqrt(h.tilt_stiffness_n_m_per_rad * h.tilt_inertia_kg_m2);
  p.finish();
  return h;
}

}  // namespace

std::string load_housing(const config::Params& p, GearPairParams& g) {
  (void)p.text_or("description", "");  // where the assumed values come from
  g.driver_housing = load_one_housing(p.child("driver"));
  g.driven_housing = load_one_housing(p.child("driven"));
  const config::Params s = p.child("sensor");
  g.sensor.housing = s.choice("housing", {"driver", "driven"}) == "driver" ? 1 : 2;
  g.sensor.position_m = vector3(s, "position_m", -10, 10);
  const config::Params ax = s.child("axes");
  for (int r = 0; r < 3; ++r) g.sensor.axes.row(r) = vector3(ax, r == 0 ? "x" : r == 1 ? "y" : "z", -1, 1).transpose();
  ax.finish();
  if (!(g.sensor.axes * g.sensor.axes.transpose()).isIdentity(1e-6) || g.sensor.axes.determinant() < 0)
    throw config::ConfigError(s.where("axes") + ": the sensor's x, y, z axes (unit vectors in model axes) must be "
                              "orthonormal and right-handed");
  const std::string location = s.text("location");
  s.finish();
  p.finish();
  return location;
}

GearPairParams load_gear_pair(const config::Params& p, double driver_speed_rpm) {
  GearPairParams g;
  g.geometry = GearPairGeometry::load(p.child("geometry"));
  {
    config::Params k = p.child("mesh_stiffness");
    const std::string model = k.choice("model", {"iso6336", "rectangular", "constant"});
    try {
      if (model == "iso6336")
        g.stiffness = MeshStiffness::iso6336(g.geometry);
      else if (model == "rectangular")
        g.stiffness = MeshStiffness::rectangular(k.positive("mean_n_per_m"), g.geometry.contact_ratio(),
                                                 k.number_in("double_to_single", 1, 10));
      else
        g.stiffness = MeshStiffness::constant(k.positive("mean_n_per_m"));
    } catch (const std::invalid_argument& e) {
      throw config::ConfigError(k.where("model") + ": " + e.what());
    }
    k.finish();
  }
  g.driver = load_body(p.child("driver"));
  g.driven = load_body(p.child("driven"));
  const double zeta_m = p.number_in("mesh_damping_ratio", 0, 1);
  const double i1 = g.driver.inertia_kg_m2, i2 = g.driven.inertia_kg_m2;
  const double rb1 = g.geometry.base_radius_m(1), rb2 = g.geometry.base_radius_m(2);
  const double m_eq = i1 * i2 / (i1 * rb2 * rb2 + i2 * rb1 * rb1);
  g.mesh_damping_n_s_per_m = 2 * zeta_m * std::sqrt(g.stiffness.mean_n_per_m() * m_eq);
  g.backlash_half_m = p.number_in("backlash_half_width_um", 0, 1e4) * 1e-6;
  for (const config::Params& h : p.children("transmission_error")) {
    TransmissionErrorHarmonic t;
    t.order = static_cast<int>(h.integer_in("order", 1, 50));
    t.amplitude_m = h.number_in("amplitude_um", 0, 1e3) * 1e-6;
    t.phase_rad = h.number("phase_deg") * M_PI / 180;
    h.finish();
    g.transmission_error.push_back(t);
  }
  g.friction_coefficient = p.number_in("friction_coefficient", 0, 1);
  g.pitch_point_phase = p.has("pitch_point_phase") ? p.number_in("pitch_point_phase", 0, 1) : 0.5;
  g.load_torque_n_m = p.number_in("load_torque_n_m", 0, 1e6);
  if (auto m = p.optional_child("motor")) {
    g.motor_stiffness_n_m_per_rad = m->number_in("stiffness_n_m_per_rad", 0, 1e12);
    g.motor_damping_n_m_s_per_rad = m->number_in("damping_n_m_s_per_rad", 0, 1e12);
    m->finish();
  }
  if (auto m = p.optional_child("misalignment")) {
    g.misalignment_rad = m->number_in("angle_rad", -0.1, 0.1);
    g.load_offset_m = m->number_in("load_offset_m", -1, 1);
    m->finish();
  }
  if (!(driver_speed_rpm > 0)) throw config::ConfigError(p.origin() + ": driver speed must be > 0 rpm");
  g.driver_speed_rpm = driver_speed_rpm;
  p.finish();
  return g;
}

}  // namespace pdrig::sim::gear
