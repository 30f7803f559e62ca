#pragma once
// The filling-rate study table (the source paper's Table 4): one figure per run
// (normally the vector RMS acceleration), tabulated by filling rate (rows) and
// speed (columns), with the best filling rate per speed and its reduction against
// the no-particle run at that speed:
//   reduction_db = 20 log10(baseline / best)   (> 0 means the damper helps)
//   reduction_percent = 100 (1 - best / baseline)
// Runs at the same point (same_speed_tolerance_rpm, same_fill_tolerance below) are
// averaged as RMS values should be: sqrt(mean(v^2)).

#include <optional>
#include <string>
#include <vector>

namespace pdrig::daq {

/// Two runs are at the same test point when their speeds differ by at most
/// same_speed_tolerance_rpm and their filling rates (fractions, 0..1) by at most
/// same_fill_tolerance. The study table, the report and the pairing of measured with
/// simulated runs (compare/) all use these, so "same point" means one thing.
/// The docs state the values (docs/compare-json.md, docs/live-twin.md, docs/calibrate.md):
/// change them there too.
inline constexpr double same_speed_tolerance_rpm = 0.5;
inline constexpr double same_fill_tolerance = 1e-6;

struct StudyPoint {
  double speed_rpm;     ///< NaN = unknown (gets its own column)
  double filling_rate;  ///< NaN = not applicable (its own row); 0 = no particles
  double value;
};

struct StudyBest {
  double speed_rpm;
  double filling_rate;                 ///< NaN if no run with particles at this speed
  double value;
  std::optional<double> baseline;      ///< value at filling rate 0, if measured
  std::optional<double> reduction_db;
  std::optional<double> reduction_percent;
};

struct StudyTable {
  std::string metric;                  ///< e.g. "vector_rms"
  std::string unit;                    ///< e.g. "m/s^2"
  std::vector<double> speeds_rpm;      ///< ascending, NaN last
  std::vector<double> filling_rates;   ///< ascending, NaN last
  /// cells[row][column]; nullopt where no run was made.
  std::vector<std::vector<std::optional<double>>> cells;
  std::vector<std::vector<int>> runs;  ///< runs averaged per cell
  std::vector<StudyBest> best;         ///< one per speed column that has runs with particles
};

StudyTable make_study_table(const std::vector<StudyPoint>& points, std::string metric,
                            std::string unit);

}  // namespace pdrig::daq
