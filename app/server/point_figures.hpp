#pragma once
// What the live twin shows of a simulated point and of a finished run against it
// (docs/live-twin.md). A point file (a simulated session of one point) is analysed
// by daq::analyze_run twice: with the live view's settings (Welch, Hann, nperseg =
// live.nperseg, 50 % overlap, mean; GET /api/sim/point and the overlay in /api/live)
// and with the daemon's "analysis" settings (the comparison of a finished run, as
// the served reports and `pdrig compare` compute it). The simulated sensor is the one
// compare pairs with a measured sensor (simulated_run()).
// Threading: pure functions on values; the caller serialises HDF5 access.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "compare/session_comparison.hpp"
#include "config/analysis_config.hpp"
#include "daq/run_analysis.hpp"

namespace pdrig::app::server {

struct PointFigures {
  double speed_rpm = 0, filling_rate = 0;
  daq::RunResult live;    ///< live-view settings
  daq::RunResult report;  ///< the daemon's analysis settings
};

/// The analysis settings of the live view (daq::LiveAnalysis): Hann, nperseg, 50 %.
config::AnalysisConfig live_analysis_config(const config::AnalysisConfig& base, std::size_t nperseg);

/// Index of the run of a simulated session compare pairs with a measured sensor: the first
/// run of compare::default_sensor() (the bearing cap when the session has it), else its first run.
std::size_t simulated_run(const daq::SessionInfo& s);

/// Analyses a stored point. Throws (FormatError, ConfigError, ShortRunError).
PointFigures analyse_point(const std::filesystem::path& file, const config::AnalysisConfig& report_cfg,
                           std::size_t live_nperseg);

/// GET /api/sim/point: speed_rpm, filling_rate, sample_rate_hz, rms {x, y, z, vector},
/// frequency_hz, amplitude {axis: [...]}, psd {axis: [...]}, units.
nlohmann::json point_json(const PointFigures& p);

/// The point's PSD and RMS for the overlay of one sensor's /api/live answer `live`:
/// its PSD on the live grid (bins f = k fs/nperseg of the sensor, merged as /api/live
/// merges them: the maximum over each merged group), null above the point's Nyquist
/// frequency or for an axis the point lacks.
nlohmann::json overlay_json(const PointFigures& p, const nlohmann::json& live, std::size_t live_nperseg);

/// The comparison of a finished run with its point, as `pdrig compare` defines it
/// (compare/session_comparison.hpp): per axis rms_measured, rms_simulated,
/// rms_error_percent, log_spectrum_correlation; vector RMS the same; the match.
nlohmann::json comparison_json(const daq::RunResult& measured, const daq::RunResult& simulated,
                               const compare::CompareOptions& options);

}  // namespace pdrig::app::server
