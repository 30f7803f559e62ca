#include "daq/analysis/detrend.hpp"

#include <stdexcept>
#include <string>

namespace pdrig::daq {

Detrend parse_detrend(std::string_view name) {
  if (name == "none") return Detrend::none;
  if (name == "constant") return Detrend::constant;
  if (name == "linear") return Detrend::linear;
  throw std::invalid_argument("detrend = \"" + std::string(name) +
                              "\": expected one of none, constant, linear");
}

std::string_view detrend_name(Detrend d) {
  switch (d) {
    case Detrend::none: return "none";
    case Detrend::constant: return "constant";
    case Detrend::linear: return "linear";
  }
  return "?";
}

}  // namespace pdrig::daq
