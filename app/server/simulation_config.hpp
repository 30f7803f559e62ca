#pragma once
// The optional "simulation" object of the daemon config: the live twin's case, its
// overrides, how many points run at once and how (docs/live-twin.md). Read through
// config::Params, so an error names the file, the key, the value and the expectation;
// the case is loaded once here (without, then with the overrides) so a missing or bad
// case file is refused under simulation.case and a bad override under simulation.set.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/params.hpp"

namespace pdrig::app::server {

struct SimulationConfig {
  std::filesystem::path case_file;       ///< resolved against the config's folder
  std::vector<std::string> set;          ///< "key.path=value" overrides, in order
  int jobs = 1;                          ///< points simulated at once
  int threads_per_job = 1;               ///< DEM OpenMP threads of each point
  int nice = 10;                         ///< CPU priority of the children (0..19, higher = lower priority)
  std::filesystem::path cache_folder;    ///< the point store; resolved against the config's folder
  std::string launcher;                  ///< command template with {command} (and {threads}); empty = local
  double timeout_s = 3600;               ///< a point running longer is killed and failed
};

/// Reads `p` (the "simulation" object); `config_dir` resolves relative paths;
/// `recording_folder` gives the default cache folder (<recording_folder>/sim-points).
SimulationConfig load_simulation_config(const config::Params& p, const std::filesystem::path& config_dir,
                                        const std::filesystem::path& recording_folder);

}  // namespace pdrig::app::server
