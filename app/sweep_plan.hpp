#pragma once
// The points of a filling-rate study and their store. A sweep is every speed times every
// filling rate plus the no-particle baseline (fill 0) at each speed. Each finished point
// is kept as its own simulated session `<label>.h5` in the point folder (default
// `<out>.points/`), written atomically, so a killed sweep loses only the points that
// were running: on restart, points already in the folder are checked against the case
// (digest of its text) and skipped. The merged output is written at the end from the
// point files, in speed then filling-rate order.
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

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
};

/// Speeds x (fills and 0), sorted and deduplicated.
SweepPlan make_sweep_plan(const sim::SimCase& c, std::vector<double> speeds_rpm, std::vector<double> fills,
                          const std::filesystem::path& dir);

/// Which points already have a valid file. Throws ConfigError naming the file when one
/// was simulated from a different case or holds another point.
std::vector<bool> finished_points(const SweepPlan& plan);

/// HDF5 (Debian's build) is not thread-safe: every HDF5 call of a sweep runs under this.
std::mutex& hdf5_mutex();

/// Writes a finished point into the store (atomically) under hdf5_mutex().
void store_point(const SweepPlan& plan, std::size_t index, const sim::SimCase& c, const sim::PointResult& r);

/// Reads every point file and writes the merged session `out`; returns the points.
std::vector<sim::PointResult> merge_sweep(const SweepPlan& plan, const sim::SimCase& c, const std::filesystem::path& out);

}  // namespace pdrig::app
