#include "daq/emulator/damper_model.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pdrig::daq {

namespace {

double gaussian(double x, double width) { return std::exp(-0.5 * (x / width) * (x / width)); }

[[noreturn]] void bad_argument(const char* name, double value, const char* expected) {
  std::ostringstream os;
  os << "damper model: " << name << " = " << value << ": " << expected;
  throw std::invalid_argument(os.str());
}

}  // namespace

double damper_filling_shape(const DamperModel& m, double phi) {
  if (!(phi >= 0.0 && phi <= 1.0)) bad_argument("filling_rate", phi, "must be in [0, 1]");
  const double x = std::min(phi / m.onset_filling_rate, 1.0);
  const double onset = x * x * (3.0 - 2.0 * x);
  const double d = phi - m.optimum_filling_rate;
  const double broad = gaussian(d, d < 0 ? m.broad_width_below : m.broad_width_above);
  const double sharp = gaussian(d, m.sharp_width);
  return onset * ((1.0 - m.sharp_share) * broad + m.sharp_share * sharp);
}

double damper_speed_depth(const DamperModel& m, double speed_rpm) {
  if (!(speed_rpm >= 0.0 && std::isfinite(speed_rpm)))
    bad_argument("speed_rpm", speed_rpm, "must be finite and >= 0");
  if (speed_rpm == 0.0) return 0.0;
  const double x = std::log(speed_rpm / m.peak_speed_rpm);
  return m.peak_depth *
         gaussian(x, x <= 0 ? m.log_speed_width_below : m.log_speed_width_above);
}

double damper_attenuation(const DamperModel& m, double speed_rpm, double filling_rate) {
  const double g = damper_filling_shape(m, filling_rate);
  const double d = damper_speed_depth(m, speed_rpm);
  return 1.0 - d * g;
}

double damper_attenuation(double speed_rpm, double filling_rate) {
  return damper_attenuation(DamperModel{}, speed_rpm, filling_rate);
}

}  // namespace pdrig::daq
