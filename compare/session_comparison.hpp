#pragma once
// Comparison of a simulated with a measured session (the validation step of the
// study: paper Fig. 12-13 and 17-18, Table 4). Both sessions are analysed by
// daq::analyze_run with the same analysis parameters and tabulated by
// daq::make_study_table; this file only pairs their runs and computes the metrics
// that need both sides. Definitions (m = measured, s = simulated, sums over the
// common-grid bins inside the comparison band):
//   rms_error_percent      = 100 (rms_s - rms_m) / rms_m
//   level_difference_db    = 20 log10(rms_s / rms_m)
//   log_spectrum_correlation = Pearson correlation of log10 P_m and log10 P_s
//                            (PSD, density), bins where both are > 0
//   spectrum_offset_db     = mean of 10 log10(P_s / P_m) over the same bins
//   frac                   = (sum sqrt(P_m P_s))^2 / (sum P_m * sum P_s): the frequency
//                            response assurance criterion (Heylen, Lammens & Sas, "Modal
//                            Analysis Theory and Testing", 1997) applied to the amplitude
//                            sqrt(P) of auto spectra, so without phase; 1 = same shape,
//                            insensitive to a gain
//   per mesh harmonic k:   the strongest amplitude-spectrum maximum within
//                            +- search half-width of k f_mesh of each run (interpolated by
//                            daq::find_peaks, amplitude corrected by daq::window_gain, as
//                            daq::analyze_run does); frequency_error_hz = f_s - f_m,
//                            amplitude_error_percent = 100 (A_s - A_m) / A_m
// Common grid: bin width = the coarser of the two spectra's, f_k = k df up to the
// lower Nyquist frequency. A spectrum on that very grid is used as is; a finer one is
// averaged over each common bin [f_k - df/2, f_k + df/2] (integral of its piecewise-
// linear interpolant / df), which keeps band power.
// Pairing: every simulated run is paired with the measured run at the nearest speed
// and, among the measured runs at that speed (within 0.5 rpm), the nearest filling
// rate; "exact" when the speed is within 0.5 rpm and the filling rate within 1e-6
// (daq::same_speed_tolerance_rpm, daq::same_fill_tolerance), else "nearest" with the
// differences stated.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "config/analysis_config.hpp"
#include "daq/run_analysis.hpp"
#include "daq/study_table.hpp"

namespace pdrig::compare {

/// One session, analysed run by run, with its study table and file metadata.
struct SessionAnalysis {
  std::filesystem::path path;
  daq::SessionInfo info;
  std::vector<daq::RunResult> runs;
  std::vector<daq::SkippedRun> skipped;  ///< runs too short for one Welch segment
  daq::StudyTable table;
  config::AnalysisConfig analysis;
  /// The sensor whose runs were analysed ("" = every run: a session with one sensor, or a
  /// measured session; see analyze_session).
  std::string sensor_id;
  /// Every root attribute of the HDF5 file (and of a /simulation group, if any) as text,
  /// for provenance: whatever the writer recorded (e.g. a simulation case) is shown.
  std::vector<std::pair<std::string, std::string>> metadata;
};

/// progress(run, runs, label) before each run.
using ProgressFn = std::function<void(std::size_t, std::size_t, const std::string&)>;

/// Opens `file` (pdrig session, manifest or recorded file, as `pdrig analyze` does),
/// analyses the runs of one sensor with `cfg` and tabulates cfg.table_metric. `sensor_id`
/// empty: the default sensor, which is `sim-bearing-cap` when the session has it (a
/// simulated session carries it and `sim-gear-centre`, docs/sim-case.md "Sensors": the
/// bearing cap is what the bench measures), otherwise every run. A sensor_id the session
/// does not have is a ConfigError listing its sensors. Throws on bad input
/// (daq::FormatError, config::ConfigError naming the file).
SessionAnalysis analyze_session(const std::filesystem::path& file, const config::AnalysisConfig& cfg,
                                const ProgressFn& progress = {}, const std::string& sensor_id = "");

/// The sensor pdrig compares and tabulates by default in a session with these sensors:
/// `sim-bearing-cap` if present, else "" (every run).
std::string default_sensor(const daq::SessionInfo& info);

struct CompareOptions {
  double band_low_hz = 10;  ///< comparison band for correlation, offset and FRAC [Hz]
  /// Upper band edge [Hz]; clipped to the common Nyquist frequency (infinity: up to it).
  double band_high_hz = std::numeric_limits<double>::infinity();
  int mesh_harmonics = 3;   ///< harmonics of the mesh frequency whose peaks are compared
  /// Half-width of the peak search around k f_mesh [Hz]; 0 = automatic:
  /// max(2 bins, 0.45 f_driver_shaft), which stays inside the first shaft sidebands.
  double peak_search_hz = 0;
  bool exact_only = false;  ///< drop "nearest" pairs
};

enum class Match { exact, nearest };
std::string match_name(Match m);

/// A spectral maximum near a mesh harmonic.
struct PeakReading {
  double frequency_hz = 0;
  double amplitude = 0;  ///< peak amplitude in the sample unit, scalloping corrected
};

struct HarmonicComparison {
  int harmonic = 0;                 ///< k
  double line_measured_hz = 0;      ///< k f_mesh at the measured run's speed
  double line_simulated_hz = 0;     ///< k f_mesh at the simulated run's speed
  std::optional<PeakReading> measured, simulated;  ///< nullopt: no maximum in the window
  double frequency_error_hz = std::numeric_limits<double>::quiet_NaN();
  double amplitude_error_percent = std::numeric_limits<double>::quiet_NaN();
};

struct AxisComparison {
  std::string axis;
  double rms_measured = 0, rms_simulated = 0;
  double rms_error_percent = 0;
  double level_difference_db = 0;
  double log_spectrum_correlation = 0;
  double spectrum_offset_db = 0;
  double frac = 0;
  std::size_t band_bins = 0;  ///< common-grid bins used by the three spectral metrics
  std::vector<HarmonicComparison> harmonics;
};

struct RunPair {
  std::size_t measured = 0, simulated = 0;  ///< indices into SessionAnalysis::runs
  Match match = Match::exact;
  double speed_difference_rpm = 0;          ///< simulated - measured
  double filling_rate_difference = 0;       ///< simulated - measured
  double common_bin_width_hz = 0;
  double band_low_hz = 0, band_high_hz = 0; ///< as used on the common grid
  double vector_rms_measured = 0, vector_rms_simulated = 0;
  double vector_rms_error_percent = 0;
  double vector_level_difference_db = 0;
  std::vector<AxisComparison> axes;         ///< axes present in both, measured order
};

/// Best filling rate and reduction per speed, from the two study tables.
struct SpeedComparison {
  double speed_rpm_measured = 0, speed_rpm_simulated = 0;
  Match match = Match::exact;
  daq::StudyBest measured, simulated;
  /// simulated - measured; NaN when one side lacks a best fill or a baseline.
  double best_filling_rate_difference = std::numeric_limits<double>::quiet_NaN();
  double reduction_db_difference = std::numeric_limits<double>::quiet_NaN();
};

struct Comparison {
  CompareOptions options;
  std::vector<RunPair> pairs;                   ///< in simulated-run order
  std::vector<std::size_t> unpaired_measured;   ///< measured runs no simulated run paired with
  std::vector<std::size_t> dropped_simulated;   ///< simulated runs without an exact partner (exact_only)
  std::vector<SpeedComparison> speeds;          ///< per simulated speed with a best fill
};

/// Throws config::ConfigError for bad options (band, harmonics) or when the sessions
/// share no axis name or either holds no run.
Comparison compare_sessions(const SessionAnalysis& measured, const SessionAnalysis& simulated,
                            const CompareOptions& options);

/// Density spectrum of one axis on a common grid (see the file comment).
struct CommonGrid {
  double bin_width_hz = 0;
  std::vector<double> frequency_hz;
};
CommonGrid common_grid(const daq::Spectrum& a, const daq::Spectrum& b);
std::vector<double> resample_density(const daq::Spectrum& s, std::size_t axis, const CommonGrid& grid);

/// The strongest maximum of `amplitude` within [centre - half_width, centre + half_width].
std::optional<PeakReading> peak_near(const daq::RunResult& r, std::size_t axis, double centre_hz,
                                     double half_width_hz);

}  // namespace pdrig::compare
