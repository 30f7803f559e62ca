#pragma once
// What `pdrig calibrate` fits (docs/calibrate.md): the uncertain parameters of a case,
// each a number at a key path of the case (the --set paths, array elements by index),
// with bounds that contain the case's value; the optimiser's normalised coordinate
// u in [0, 1] maps to the value linearly, or logarithmically when the bounds are positive
// and span a decade or more (stiffnesses known to a factor of a few).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pdrig::app {

struct CalibrationParameter {
  std::string key;          ///< e.g. gear_pair.driver.bearing_stiffness_n_per_m
  double initial = 0;       ///< the case's value
  double lower = 0, upper = 0;
  bool log_scale = false;   ///< u maps to log(value)

  double value_at(double u) const;  ///< u in [0, 1] -> value
  double u_of(double value) const;  ///< inverse of value_at
  /// d value / d u at u (for the std in the parameter's own unit).
  double slope_at(double u) const;
};

/// Parses "KEY.PATH=LO:HI" and checks it against the case JSON (`origin` names the
/// case): the key must hold a number, LO < HI, LO <= value <= HI. Throws ConfigError
/// naming the key.
CalibrationParameter parse_calibration_parameter(const std::string& spec, const nlohmann::json& case_json,
                                                 const std::string& origin);

/// The number at a key path of `j` (object keys and array indices separated by dots).
/// Throws ConfigError naming the key when the path is missing or does not hold a number.
double number_at_key(const nlohmann::json& j, const std::string& key, const std::string& origin);

/// "key=value" for config::apply_override, exact to the last bit (%.17g).
std::string override_of(const std::string& key, double value);

}  // namespace pdrig::app
