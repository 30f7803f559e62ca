#pragma once
// Unit conversions at the edges. pdrig keeps SI in memory and on disk; rpm, g and
// sensor sensitivities in mV/g enter only through these functions.

#include <string>
#include <string_view>

namespace pdrig::config {

inline constexpr double standard_gravity_m_per_s2 = 9.80665;  // ISO 80000-3

inline constexpr double rpm_to_hz(double rpm) { return rpm / 60.0; }
inline constexpr double rpm_to_rad_per_s(double rpm) { return rpm * 2.0 * 3.14159265358979323846 / 60.0; }

/// Raw value -> output value: out = (raw - offset) * scale, in `unit`.
struct Calibration {
  double offset = 0;       ///< in the raw unit
  double scale = 1;        ///< output unit per raw unit
  std::string unit;        ///< unit after scaling ("m/s^2" when resolvable)
  std::string raw_unit;    ///< as given
  std::string sensitivity_text;
  double apply(double raw) const { return (raw - offset) * scale; }
};

/// Builds the raw->SI conversion. `raw_unit`: "m/s^2" (or "m/s2"), "mm/s^2", "g",
/// "V", "mV", "counts", or "" for unknown. `sensitivity`: e.g. "100 mV/g",
/// "0.0102 V/(m/s^2)", "256 counts/g"; required to reach m/s^2 from V, mV or counts,
/// rejected for mechanical units. Without one, electrical values stay in their unit.
/// Throws ConfigError naming `what` (the option or key) on anything unparsable.
Calibration make_calibration(std::string_view raw_unit, std::string_view sensitivity,
                             double offset, std::string_view what);

}  // namespace pdrig::config
