#pragma once
// Machine-readable forms of a comparison: the JSON document of docs/compare-json.md
// and flat CSV tables (one row per pair and axis; one row per speed). NaN (unknown,
// not applicable) becomes JSON null and an empty CSV cell.

#include <ostream>

#include <nlohmann/json.hpp>

#include "compare/session_comparison.hpp"

namespace pdrig::compare {

inline constexpr int compare_json_version = 1;

/// File, session metadata, source, synthetic flag and run count of one side.
nlohmann::json session_json(const SessionAnalysis& s);
nlohmann::json to_json(const CompareOptions& o);
nlohmann::json to_json(const Comparison& c, const SessionAnalysis& measured, const SessionAnalysis& simulated);

/// The whole document: version, software, analysis parameters, both sessions, comparison.
nlohmann::json comparison_document(const SessionAnalysis& measured, const SessionAnalysis& simulated,
                                   const Comparison& c);

/// One row per pair and axis plus a "vector" row per pair, with the mesh-harmonic
/// peak columns h<k>_* for k = 1..options.mesh_harmonics.
void write_pairs_csv(std::ostream& os, const Comparison& c, const SessionAnalysis& measured,
                     const SessionAnalysis& simulated);
/// One row per speed: best filling rate and reduction of both sides.
void write_speeds_csv(std::ostream& os, const Comparison& c, const std::string& metric_unit);

/// Number formatting shared by the CSV writers: %.10g, empty for NaN.
std::string csv_number(double v);

}  // namespace pdrig::compare
