#pragma once
// Number and label formatting shared by the report's figures (captions, legends) and
// its HTML page. Internal to compare/report*.cpp.

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

#include "compare/svg_plot.hpp"

namespace pdrig::compare::detail {

inline std::string esc(std::string_view s) { return svg::escape_xml(s); }

/// A table cell: printf format `f`, or an en dash for a value that is not finite.
inline std::string fmt(double v, const char* f = "%.4g") {
  if (!std::isfinite(v)) return "&ndash;";
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
inline std::string fmt(const std::optional<double>& v, const char* f = "%.4g") { return v ? fmt(*v, f) : "&ndash;"; }

/// Plain text (captions, legends): printf format `f`, or "n/a" for a value that is not finite.
inline std::string plain(double v, const char* f = "%g") {
  if (!std::isfinite(v)) return "n/a";
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

inline std::string fill_text(double phi) { return std::isnan(phi) ? "n/a" : plain(phi * 100.0) + " %"; }
inline std::string speed_text(double rpm) { return plain(rpm) + " rpm"; }
/// The speed part of figure names: "300rpm".
inline std::string speed_tag(double rpm) { return plain(rpm, "%.0f") + "rpm"; }

}  // namespace pdrig::compare::detail
