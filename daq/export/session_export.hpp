#pragma once
// pdrig export: a session's runs into the files other tools read (docs/export.md).
//   uff58  one universal file, dataset 58 per run and axis: function type 1 (time
//          response); with spectra also type 9 (Welch PSD) and 12 (amplitude
//          spectrum). ASCII 58 (real double, 4E20.12: every float32 sample exact) or
//          binary 58b (real single samples, real double spectra: exact).
//   mat    one MAT file (libmatio; v5 or v7.3), a struct per run.
//   wav    one float32 WAV per run (libsndfile), one channel per axis, in a folder.
//   csv    one CSV per run (9 significant digits: float32 exact), in a folder.
// Spectra come from pdrig's own analysis (daq/run_analysis.hpp) with the given
// configuration, so they equal what `pdrig analyze --psd` writes.
// Atomic: output goes to a hidden sibling renamed into place at the end, so a failed
// export leaves nothing under the target name.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "config/analysis_config.hpp"
#include "daq/session_input.hpp"

namespace pdrig::daq {

struct ExportOptions {
  std::string format;              ///< "uff58", "mat", "wav", "csv"
  bool binary = false;             ///< uff58: 58b instead of ASCII 58
  std::string mat_version = "v5";  ///< mat: "v5" or "v7.3"
  bool spectra = false;            ///< add the runs' averaged spectra
  std::vector<std::string> runs;   ///< run labels to export; empty: all
  config::AnalysisConfig analysis; ///< for the spectra
};

struct ExportSummary {
  std::size_t runs = 0;
  std::size_t datasets = 0;  ///< uff58 datasets, MAT variables, WAV/CSV files
};

/// Exports `input` to `out` (a file for uff58/mat, a folder for wav/csv). Throws
/// config::ConfigError for bad options (unknown run label, non-integer WAV rate,
/// spectra for wav) and FormatError for write failures; nothing is left at `out` then.
ExportSummary export_session(const SessionInput& input, const std::filesystem::path& out,
                             const ExportOptions& opts,
                             const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Everything an exporter needs about one run, samples in memory (frame-interleaved).
struct ExportRun {
  std::size_t index = 0;        ///< run number in the session
  RunInfo run;
  const SensorInfo* sensor = nullptr;
  std::size_t sensor_index = 0;
  std::vector<float> samples;   ///< frames * axes
  std::size_t frames = 0;
  bool has_spectra = false;
  std::vector<double> frequency_hz;
  std::vector<std::vector<double>> psd;        ///< [axis][bin], psd_unit
  std::string psd_unit;
  std::vector<std::vector<double>> amplitude;  ///< [axis][bin], sample unit
};

namespace exporters {
// One per format (uff58_export.cpp, ...); each writes every run to `path`.
void write_uff58(const SessionInfo& s, const std::vector<ExportRun>& runs,
                 const std::filesystem::path& path, bool binary);
void write_mat(const SessionInfo& s, const std::vector<ExportRun>& runs,
               const std::filesystem::path& path, const std::string& version);
void write_wav(const SessionInfo& s, const std::vector<ExportRun>& runs,
               const std::filesystem::path& folder);
void write_csv(const SessionInfo& s, const std::vector<ExportRun>& runs,
               const std::filesystem::path& folder);
/// "300rpm-88%" -> "300rpm-88pct"; a sensor suffix when the session has several.
std::string file_stem(const SessionInfo& s, const ExportRun& r);
}  // namespace exporters

}  // namespace pdrig::daq
