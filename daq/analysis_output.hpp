#pragma once
// Machine-readable forms of analysis results: the JSON document of
// docs/analysis-json.md, a flat CSV (one row per run and axis, plus a "vector"
// row), and the spectra as HDF5 or long-format CSV. NaN (unknown) becomes JSON
// null and an empty CSV cell.

#include <filesystem>
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/analysis_config.hpp"
#include "daq/run_analysis.hpp"
#include "daq/study_table.hpp"

namespace pdrig::daq {

inline constexpr int analysis_json_version = 1;

nlohmann::json to_json(const RunResult& r);
nlohmann::json to_json(const StudyTable& t);
nlohmann::json to_json(const config::AnalysisConfig& c);

/// The whole document: version, software, analysis parameters, runs, table, and the
/// runs left out ("skipped_runs": file, label, reason; empty when none was).
nlohmann::json analysis_document(const std::vector<RunResult>& runs, const StudyTable& table,
                                 const config::AnalysisConfig& cfg,
                                 const std::vector<SkippedRun>& skipped = {});

void write_csv(std::ostream& os, const std::vector<RunResult>& runs);

/// `.csv`: long format run,label,axis,frequency_hz,order,psd,amplitude;
/// anything else: HDF5 with one group per run (frequency_hz, order, psd, amplitude).
void write_spectra(const std::filesystem::path& file, const std::vector<RunResult>& runs);

}  // namespace pdrig::daq
