#pragma once
// The particle damper as the bench emulator sees it: one smooth factor that scales
// the gear-mesh part of the synthetic signal. It is a documented curve shaped after
// the paper's qualitative findings (PHYSICS.md section 1), NOT a physical model; the
// DEM-FEM simulator is where the physics lives.
//
//   attenuation(n, phi) = 1 - D(n) * g(phi)                     n: driver speed [rpm]
//
//   g(phi) = s(phi) * [ (1 - w) exp(-(phi - phi*)^2 / (2 sb^2))   broad optimum
//                      +      w  exp(-(phi - phi*)^2 / (2 sn^2)) ] sharp optimum
//            phi* = 0.88 (fine optimum; coarse sweep then peaks at 0.90 because 0.90 is
//            the coarse point nearest 0.88), sb = 0.25 below phi* and 0.08 above (a
//            nearly full cavity locks the bed), sn = 0.01, w = 0.4;
//            s(phi) = smoothstep(phi / 0.3) = 3x^2 - 2x^3 with x = min(phi / 0.3, 1), so
//            g(0) = 0 exactly, g(phi*) = 1 exactly and 0 <= g <= 1.
//
//   D(n) = Dp exp(-ln(n / np)^2 / (2 wl^2))   for n <= np     (damping grows with speed)
//          Dp exp(-ln(n / np)^2 / (2 wu^2))   for n >  np     (centrifugal pinning)
//          Dp = 0.62, np = 650 rpm, wl = 0.9, wu = 0.4;  D(0) = 0.
//          D(300) = 0.429, D(600) = 0.618, D(1000) = 0.347.
//
// Hence attenuation = 1 at phi = 0, is smallest at phi* for every speed, and never
// leaves [1 - Dp, 1].

namespace pdrig::daq {

/// Parameters of the curve above; filling rates are fractions 0..1. Defaults as documented.
struct DamperModel {
  double optimum_filling_rate = 0.88;   ///< phi*: where g = 1
  double broad_width_below = 0.25;      ///< sb for phi < phi*
  double broad_width_above = 0.08;      ///< sb for phi > phi*
  double sharp_width = 0.01;            ///< sn
  double sharp_share = 0.4;             ///< w, 0..1
  double onset_filling_rate = 0.3;      ///< s(phi) reaches 1 here; 0 < onset <= phi*
  double peak_depth = 0.62;             ///< Dp, 0 <= Dp < 1
  double peak_speed_rpm = 650;          ///< np
  double log_speed_width_below = 0.9;   ///< wl, in ln(rpm) units
  double log_speed_width_above = 0.4;   ///< wu, in ln(rpm) units
};

/// g(phi) in [0, 1]. Throws std::invalid_argument unless 0 <= filling_rate <= 1.
double damper_filling_shape(const DamperModel& model, double filling_rate);
/// D(n) in [0, Dp]. Throws std::invalid_argument for a negative or non-finite speed.
double damper_speed_depth(const DamperModel& model, double speed_rpm);
/// 1 - D(n) g(phi): the factor on the mesh-related signal components.
double damper_attenuation(const DamperModel& model, double speed_rpm, double filling_rate);
/// Same with the default DamperModel.
double damper_attenuation(double speed_rpm, double filling_rate);

}  // namespace pdrig::daq
