#pragma once
// The points of a filling-rate study. A sweep is every speed times every filling rate
// plus the no-particle baseline (fill 0) at each speed; `pdrig report --case` plans the
// points of a session's runs instead. Each finished point is kept in the point store
// (app/point_store.hpp; default `<out>.points/`), so a killed sweep loses only the
// points that were running: on restart, points already in the folder are checked
// against the case (digest of its text) and skipped. The merged output is written at
// the end from the point files, in speed then filling-rate order.
#include <filesystem>
#include <string>
#include <vector>

#include "app/point_store.hpp"
#include "sim/case/sim_case.hpp"

namespace pdrig::app {

struct SweepPoint {
  double speed_rpm = 0, filling_rate = 0;
  std::string label;            ///< point_label(): "300rpm-88%"
  std::filesystem::path file;   ///< in the point folder
};

struct SweepPlan {
  std::vector<SweepPoint> points;
  std::filesystem::path dir;
  std::string digest;           ///< of the case text
  bool baseline_added = false;  ///< fill 0 was not in the list and was added
  PointStore store() const { return {dir, digest}; }
};

/// Speeds x (fills and 0), sorted and deduplicated.
SweepPlan make_sweep_plan(const sim::SimCase& c, std::vector<double> speeds_rpm, std::vector<double> fills,
                          const std::filesystem::path& dir);

/// Exactly the given (speed, filling rate) points, in that order (no baseline added).
SweepPlan make_point_plan(const sim::SimCase& c, const std::vector<std::pair<double, double>>& points,
                          const std::filesystem::path& dir);

/// Which points already have a valid file. Throws ConfigError naming the file when one
/// was simulated from a different case or holds another point.
std::vector<bool> finished_points(const SweepPlan& plan);

/// Reads every point file and writes the merged session `out`; returns the points.
std::vector<sim::PointResult> merge_sweep(const SweepPlan& plan, const sim::SimCase& c, const std::filesystem::path& out);

}  // namespace pdrig::app
