#include "sim/gear/gear_geometry.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "config/value_text.hpp"

namespace pdrig::sim::gear {

double GearPairGeometry::pitch_radius_m(int gear) const {
  return module_m * (gear == 1 ? driver_teeth : driven_teeth) / 2.0;
}

double GearPairGeometry::base_radius_m(int gear) const {
  return pitch_radius_m(gear) * std::cos(pressure_angle_rad);
}

double GearPairGeometry::tip_radius_m(int gear) const {
  const double x = gear == 1 ? driver_profile_shift : driven_profile_shift;
  return pitch_radius_m(gear) + module_m * (addendum_coefficient + x);
}

double GearPairGeometry::center_distance_m() const {
  return pitch_radius_m(1) + pitch_radius_m(2) + module_m * (driver_profile_shift + driven_profile_shift);
}

double GearPairGeometry::working_pressure_angle_rad() const {
  return std::acos((base_radius_m(1) + base_radius_m(2)) / center_distance_m());
}

double GearPairGeometry::contact_ratio() const {
  const double rb1 = base_radius_m(1), rb2 = base_radius_m(2);
  const double ra1 = tip_radius_m(1), ra2 = tip_radius_m(2);
  const double path = std::sqrt(ra1 * ra1 - rb1 * rb1) + std::sqrt(ra2 * ra2 - rb2 * rb2) -
                      center_distance_m() * std::sin(working_pressure_angle_rad());
  const double base_pitch = M_PI * module_m * std::cos(pressure_angle_rad);
  return path / base_pitch;
}

void GearPairGeometry::validate() const {
  if (!(module_m > 0)) throw std::invalid_argument("module " + config::value_text(module_m) + " m: must be > 0");
  if (driver_teeth < 6 || driven_teeth < 6) throw std::invalid_argument("tooth counts " + std::to_string(driver_teeth) + " and " + std::to_string(driven_teeth) + ": must be >= 6");
  if (!(pressure_angle_rad > 0 && pressure_angle_rad < M_PI / 4))
    throw std::invalid_argument("pressure angle " + config::value_text(pressure_angle_rad * 180 / M_PI) + " deg: must be in (0, 45)");
  if (!(face_width_m > 0)) throw std::invalid_argument("face width " + config::value_text(face_width_m) + " m: must be > 0");
  const double eps = contact_ratio();
  if (!(eps >= 1.0) || !(eps < 3.0))
    throw std::invalid_argument("contact ratio " + config::value_text(eps) + ": outside [1, 3)");
}

GearPairGeometry GearPairGeometry::load(const config::Params& p) {
  GearPairGeometry g;
  g.module_m = p.positive("module_mm") * 1e-3;
  g.driver_teeth = static_cast<int>(p.integer_in("driver_teeth", 6, 1000));
  g.driven_teeth = static_cast<int>(p.integer_in("driven_teeth", 6, 1000));
  g.pressure_angle_rad = p.number_in("pressure_angle_deg", 0, 45, true, true) * M_PI / 180.0;
  g.face_width_m = p.positive("face_width_mm") * 1e-3;
  g.addendum_coefficient = p.number_in("addendum_coefficient", 0.5, 1.5);
  if (p.has("driver_profile_shift")) g.driver_profile_shift = p.number_in("driver_profile_shift", -1, 1);
  if (p.has("driven_profile_shift")) g.driven_profile_shift = p.number_in("driven_profile_shift", -1, 1);
  p.finish();
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(p.origin() + ": gear pair: " + e.what());
  }
  return g;
}

}  // namespace pdrig::sim::gear
