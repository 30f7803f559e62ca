#pragma once
// Involute spur gear pair geometry (standard, unmodified center distance unless the
// profile shift coefficients say otherwise; ISO 21771 / Maitra, Handbook of Gear
// Design). SI units: lengths in m, angles in rad.
//   pitch radius r = m z / 2, base radius r_b = r cos(alpha), tip radius
//   r_a = r + m (h_a + x), working center distance a = (r_1 + r_2) + m (x_1 + x_2)
//   (approximation valid for small shifts), transverse contact ratio
//   eps = (sqrt(r_a1^2 - r_b1^2) + sqrt(r_a2^2 - r_b2^2) - a sin(alpha_w)) / (pi m cos alpha),
//   with cos(alpha_w) = (r_b1 + r_b2) / a; mesh frequency f_m = z_1 n_1 / 60.

#include "config/params.hpp"

namespace pdrig::sim::gear {

struct GearPairGeometry {
  double module_m = 0;
  int driver_teeth = 0;
  int driven_teeth = 0;
  double pressure_angle_rad = 0;
  double face_width_m = 0;
  double addendum_coefficient = 1.0;   ///< h_a* (tip height / module)
  double driver_profile_shift = 0.0;   ///< x_1
  double driven_profile_shift = 0.0;   ///< x_2

  /// Reads {module_mm, driver_teeth, driven_teeth, pressure_angle_deg, face_width_mm,
  /// addendum_coefficient, driver_profile_shift, driven_profile_shift}; mm and degrees
  /// are converted here. Throws ConfigError naming the key for values that give no
  /// valid involute mesh (contact ratio < 1, undercut-free check not made).
  static GearPairGeometry load(const config::Params& p);

  double pitch_radius_m(int gear) const;        ///< gear 1 = driver, 2 = driven
  double base_radius_m(int gear) const;
  double tip_radius_m(int gear) const;
  double center_distance_m() const;
  double working_pressure_angle_rad() const;
  double contact_ratio() const;
  double ratio() const { return static_cast<double>(driven_teeth) / driver_teeth; }
  double mesh_frequency_hz(double driver_speed_rpm) const { return driver_teeth * driver_speed_rpm / 60.0; }
  /// Throws std::invalid_argument with the reason when the geometry cannot mesh.
  void validate() const;
};

}  // namespace pdrig::sim::gear
