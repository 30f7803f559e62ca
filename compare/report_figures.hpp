#pragma once
// The report's figures, per speed of the measured session (names and content:
// compare/report.hpp, docs/report.md). Internal to compare/report*.cpp.

#include <vector>

#include "compare/report.hpp"

namespace pdrig::compare::detail {

/// Upper end of the spectrum figures [Hz]: options.spectrum_max_hz (0 = no limit),
/// never above the lowest Nyquist frequency of the runs of either session.
double max_frequency(const SessionAnalysis& measured, const SessionAnalysis* simulated, const ReportOptions& o);

/// Every figure of the report, speed by speed (ascending, as the measured table's
/// columns): spectra-*-particles, -no-particles, -calibration, -best-fill, rms-*.
/// `comparison` is given with `simulated`; `uncalibrated` adds the calibration figures.
std::vector<Figure> report_figures(const SessionAnalysis& measured, const SessionAnalysis* simulated,
                                   const SessionAnalysis* uncalibrated, const Comparison* comparison,
                                   const ReportOptions& o, double max_hz);

}  // namespace pdrig::compare::detail
