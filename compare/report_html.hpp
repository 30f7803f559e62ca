#pragma once
// The report's HTML page: one self-contained document (inline CSS and SVG, no
// scripts, nothing fetched), sections summary, spectra, rms, tables, provenance
// (docs/report.md). Internal to compare/report*.cpp.

#include <string>

#include "compare/report.hpp"

namespace pdrig::compare::detail {

/// The page for a report whose title, comparison, figures and json are filled in;
/// it quotes json["created_utc"] and json["report_options"].
std::string report_html(const Report& rep, const SessionAnalysis& measured, const SessionAnalysis* simulated,
                        const ReportOptions& o);

}  // namespace pdrig::compare::detail
