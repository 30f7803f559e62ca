#pragma once
// The text of a number in an error message: the shortest text that reads back as the value,
// as config::Params prints values from a file ("1e-07", "-1.0"), so that a message names what
// was given (std::to_string's six fixed decimals print 1e-7 as "0.000000").

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

namespace pdrig::config {

inline std::string value_text(double v) {
  if (std::isnan(v)) return "nan";  // JSON has no NaN or infinity: it would print "null"
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return nlohmann::json(v).dump();
}

}  // namespace pdrig::config
