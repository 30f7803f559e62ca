#include "compare/report_runs.hpp"

#include <cmath>

#include "daq/study_table.hpp"

namespace pdrig::compare::detail {

bool near_speed(double a, double b) { return std::abs(a - b) <= daq::same_speed_tolerance_rpm; }

std::size_t find_run(const SessionAnalysis& s, double rpm, double fill) {
  for (std::size_t i = 0; i < s.runs.size(); ++i)
    if (near_speed(s.runs[i].run.speed_rpm, rpm) &&
        std::abs(s.runs[i].run.filling_rate - fill) <= daq::same_fill_tolerance)
      return i;
  return npos;
}

const daq::StudyBest* best_at(const daq::StudyTable& t, double rpm) {
  for (const auto& b : t.best)
    if (near_speed(b.speed_rpm, rpm)) return &b;
  return nullptr;
}

std::size_t nearest_column(const daq::StudyTable& t, double rpm) {
  std::size_t best = npos;
  for (std::size_t c = 0; c < t.speeds_rpm.size(); ++c) {
    if (!std::isfinite(t.speeds_rpm[c])) continue;
    if (best == npos || std::abs(t.speeds_rpm[c] - rpm) < std::abs(t.speeds_rpm[best] - rpm)) best = c;
  }
  return best;
}

std::size_t axis_of(const daq::RunResult& r, const std::string& axis) {
  for (std::size_t a = 0; a < r.axes.size(); ++a)
    if (r.axes[a].axis == axis) return a;
  return npos;
}

}  // namespace pdrig::compare::detail
