#include "config/analysis_config.hpp"

#include "config/value_text.hpp"

namespace pdrig::config {

AnalysisConfig AnalysisConfig::load(const Params& p) {
  AnalysisConfig c;
  c.detrend = p.choice_or("detrend", detrend_names, c.detrend);
  if (auto w = p.optional_child("welch")) {
    c.welch.window = w->choice_or("window", window_names, c.welch.window);
    if (w->has("nperseg")) c.welch.nperseg = static_cast<std::size_t>(w->integer_in("nperseg", 0, 1 << 24));
    if (w->has("overlap")) c.welch.overlap = w->number_in("overlap", 0.0, 1.0, false, true);
    c.welch.detrend = w->choice_or("detrend", detrend_names, c.welch.detrend);
    c.welch.average = w->choice_or("average", average_names, c.welch.average);
    w->finish();
  }
  if (p.has("bands_hz")) {
    c.bands.clear();
    for (const Params& b : p.children("bands_hz")) {
      double lo = b.number_in("low_hz", 0.0, 1e9);
      double hi = b.positive("high_hz");
      if (!(hi > lo)) b.fail("high_hz", "must be > low_hz (" + value_text(lo) + ")");
      c.bands.push_back({lo, hi});
      b.finish();
    }
  }
  if (p.has("peak_count")) c.peak_count = static_cast<int>(p.integer_in("peak_count", 0, 100));
  if (p.has("mesh_harmonics")) c.mesh_harmonics = static_cast<int>(p.integer_in("mesh_harmonics", 0, 20));
  if (p.has("sideband_orders")) c.sideband_orders = static_cast<int>(p.integer_in("sideband_orders", 0, 10));
  c.table_metric = p.choice_or("table_metric", table_metric_names, c.table_metric);
  p.finish();
  c.validate(p.origin());
  return c;
}

void AnalysisConfig::validate(const std::string& origin) const {
  if (table_metric == "band_vector_rms" && bands.empty())
    throw ConfigError(origin + ": table_metric = band_vector_rms needs at least one band in bands_hz");
  if (welch.nperseg != 0 && welch.nperseg < 8)
    throw ConfigError(origin + ": welch.nperseg = " + std::to_string(welch.nperseg) +
                      ": must be 0 (automatic) or >= 8");
}

}  // namespace pdrig::config
