#include "config/units.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>

#include "config/params.hpp"

namespace pdrig::config {

namespace {

std::string squeeze(std::string_view s) {
  std::string out;
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c))) out += c;
  return out;
}

/// m/s^2 per one unit of a mechanical acceleration unit; 0 if not mechanical.
double mechanical_scale(const std::string& u) {
  if (u == "m/s^2" || u == "m/s2" || u == "m/s/s") return 1.0;
  if (u == "mm/s^2" || u == "mm/s2") return 1e-3;
  if (u == "g") return standard_gravity_m_per_s2;
  return 0.0;
}

/// raw units per one unit of an electrical or count unit; 0 if not one.
double electrical_scale(const std::string& u) {
  if (u == "V") return 1.0;
  if (u == "mV") return 1e-3;
  if (u == "counts" || u == "LSB") return 1.0;
  return 0.0;
}

}  // namespace

Calibration make_calibration(std::string_view raw_unit_in, std::string_view sensitivity_in,
                             double offset, std::string_view what) {
  const std::string raw_unit = squeeze(raw_unit_in);
  const std::string sens = squeeze(sensitivity_in);
  const std::string where(what);
  Calibration c;
  c.offset = offset;
  c.raw_unit = raw_unit.empty() ? "unknown" : raw_unit;
  c.sensitivity_text = std::string(sensitivity_in);

  if (raw_unit.empty()) {
    if (!sens.empty())
      throw ConfigError(where + ": a sensitivity (\"" + std::string(sensitivity_in) +
                        "\") needs the raw unit too (V, mV or counts)");
    c.unit = "unknown";
    return c;
  }
  if (double m = mechanical_scale(raw_unit); m > 0) {
    if (!sens.empty())
      throw ConfigError(where + ": unit " + raw_unit +
                        " is already an acceleration; a sensitivity applies only to V, mV or counts");
    c.scale = m;
    c.unit = "m/s^2";
    return c;
  }
  const double e = electrical_scale(raw_unit);
  if (e == 0)
    throw ConfigError(where + ": unit \"" + raw_unit +
                      "\" is not one of m/s^2, mm/s^2, g, V, mV, counts");
  if (sens.empty()) {
    c.unit = raw_unit;  // honest: without a sensitivity we cannot claim m/s^2
    return c;
  }
  // "<number><num_unit>/<den_unit>", e.g. 100mV/g, 0.0102V/(m/s^2), 256counts/g
  char* end = nullptr;
  const double value = std::strtod(sens.c_str(), &end);
  const std::string rest(end);
  const auto slash = rest.find('/');
  if (end == sens.c_str() || !(value > 0) || !std::isfinite(value) || slash == std::string::npos)
    throw ConfigError(where + ": sensitivity \"" + std::string(sensitivity_in) +
                      "\": expected <positive number> <V|mV|counts>/<g|m/s^2>, e.g. \"100 mV/g\"");
  const std::string num = rest.substr(0, slash);
  std::string den = rest.substr(slash + 1);
  if (den.size() > 2 && den.front() == '(' && den.back() == ')') den = den.substr(1, den.size() - 2);
  const double num_scale = electrical_scale(num);
  const double den_scale = mechanical_scale(den);
  if (num_scale == 0 || den_scale == 0)
    throw ConfigError(where + ": sensitivity \"" + std::string(sensitivity_in) +
                      "\": unit must be V, mV or counts per g or m/s^2");
  if ((num == "counts" || num == "LSB") != (raw_unit == "counts" || raw_unit == "LSB"))
    throw ConfigError(where + ": sensitivity \"" + std::string(sensitivity_in) +
                      "\" does not match raw unit " + raw_unit);
  // raw [raw_unit] -> volts (or counts) -> acceleration
  const double sens_raw_per_m_s2 = value * num_scale / den_scale;  // V/(m/s^2) or counts/(m/s^2)
  c.scale = e / sens_raw_per_m_s2;
  c.unit = "m/s^2";
  return c;
}

}  // namespace pdrig::config
