#pragma once
// Finding runs, table columns and axes in analysed sessions, for the report's figures
// and tables. "Same speed" and "same filling rate" are daq's same-point tolerances
// (daq/study_table.hpp). Internal to compare/report*.cpp.

#include <cstddef>
#include <string>

#include "compare/session_comparison.hpp"

namespace pdrig::compare::detail {

inline constexpr std::size_t npos = static_cast<std::size_t>(-1);

/// |a - b| <= daq::same_speed_tolerance_rpm (false when either is NaN).
bool near_speed(double a, double b);

/// Index of the run of `s` at speed `rpm` and filling rate `fill` (same point), or npos.
std::size_t find_run(const SessionAnalysis& s, double rpm, double fill);

/// The best filling rate of the table at speed `rpm`, or nullptr.
const daq::StudyBest* best_at(const daq::StudyTable& t, double rpm);

/// Column of the speed in a table nearest to rpm (npos when the table has no finite speed).
std::size_t nearest_column(const daq::StudyTable& t, double rpm);

/// Index of `axis` in the run's axes, or npos.
std::size_t axis_of(const daq::RunResult& r, const std::string& axis);

}  // namespace pdrig::compare::detail
