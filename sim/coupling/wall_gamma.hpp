#pragma once
// Gamma by component from the cavity wall: how hard the wall under the particle bed shakes
// against the field that presses the bed onto it (issue 23 item 4; docs/sim-case.md,
// "Gamma by component").
//
// Model. The DEM wall vertices p (gear-fixed axes, from the gear axis origin of the DEM frame)
// move with the damper gear's rigid motion plus, as far as the DEM walls follow it, the gear
// body's elastic motion (sim/coupling/flexible_gear.hpp (d)). Their vibration acceleration in
// the gear-fixed axes is
//   a(p) = R(theta)^T a_c + a_e + alpha z x p - (omega^2 - omega_n^2) (p_x, p_y, 0) + a_v(p)
// with a_c the gear centre's inertial acceleration (GearMotion), theta, omega, alpha the
// gear's angle, speed and angular acceleration, omega_n its nominal speed (the steady
// centripetal -omega_n^2 p is the field itself, not vibration), a_e and the elastic part of
// alpha the rigid part of the cavity's elastic motion the DEM frame follows (elastic_walls
// "rigid_part": GearMotion::wall_elastic_*), and a_v(p) the wall's own elastic acceleration
// at the vertex (elastic_walls "full": the FE body's nodal acceleration there, S q''). The
// relative (Coriolis) term 2 omega z x u' of the elastic motion is left out, as the DEM frame
// leaves it out: at micrometre amplitudes it is omega/(2 pi f) of the elastic acceleration.
// Components: radial along e_r, the unit vector from the gear axis to the wall's area
// centroid (the direction of the centrifugal field at the cavity), tangential along z x e_r,
// axial along z.
// Field: F = omega_n^2 r_c - |g_xy|, r_c the centroid's distance from the gear axis and g_xy
// gravity in the plane of rotation: the weakest pressing field over a revolution (gravity
// opposes the centrifugal field once per turn).
// Figures: RMS over the sampled instants and over the wall surface (each vertex weighted by a
// third of the area of its triangles, so the mean is the surface mean) and the peak |.| over
// instants and vertices, each component over its reference:
//   radial / F, tangential / (mu F) (mu: the particle-wall sliding friction, the tangential
//   acceleration at which a bed pressed with F starts to slip), axial / F.
// NaN where the reference is <= 0 (gravity outweighs the centrifugal field, or mu = 0).
// Units: SI; the ratios are dimensionless. The meter: wall_gamma_meter.hpp.
#include <limits>

namespace pdrig::sim::coupling {

struct WallGamma {
  long long samples = 0;                ///< instants averaged
  double radius_m = 0;                  ///< r_c
  double centrifugal_m_per_s2 = 0;      ///< omega_n^2 r_c
  double gravity_m_per_s2 = 0;          ///< |g_xy|
  double field_m_per_s2 = 0;            ///< F = omega_n^2 r_c - |g_xy|
  double friction = 0;                  ///< mu
  /// Wall vibration acceleration [m/s^2]: RMS and peak per component (top comment).
  double radial_rms_m_per_s2 = 0, tangential_rms_m_per_s2 = 0, axial_rms_m_per_s2 = 0;
  double radial_peak_m_per_s2 = 0, tangential_peak_m_per_s2 = 0, axial_peak_m_per_s2 = 0;
  /// The ratios (dimensionless; NaN where the reference is <= 0).
  double gamma_radial_rms() const { return ratio(radial_rms_m_per_s2, field_m_per_s2); }
  double gamma_tangential_rms() const { return ratio(tangential_rms_m_per_s2, friction * field_m_per_s2); }
  double gamma_axial_rms() const { return ratio(axial_rms_m_per_s2, field_m_per_s2); }
  double gamma_radial_peak() const { return ratio(radial_peak_m_per_s2, field_m_per_s2); }
  double gamma_tangential_peak() const { return ratio(tangential_peak_m_per_s2, friction * field_m_per_s2); }
  double gamma_axial_peak() const { return ratio(axial_peak_m_per_s2, field_m_per_s2); }
  static double ratio(double a, double reference) {
    return reference > 0 ? a / reference : std::numeric_limits<double>::quiet_NaN();
  }
};

}  // namespace pdrig::sim::coupling
