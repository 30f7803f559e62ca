#include "app/server/simulation_config.hpp"

#include "sim/case/sim_case.hpp"

namespace pdrig::app::server {

SimulationConfig load_simulation_config(const config::Params& p, const std::filesystem::path& config_dir,
                                        const std::filesystem::path& recording_folder) {
  SimulationConfig s;
  const std::filesystem::path given = p.text("case");
  s.case_file = std::filesystem::absolute(given.is_absolute() ? given : config_dir / given);
  if (p.has("set")) s.set = p.texts("set");
  if (p.has("jobs")) s.jobs = static_cast<int>(p.integer_in("jobs", 1, 1024));
  if (p.has("threads_per_job")) s.threads_per_job = static_cast<int>(p.integer_in("threads_per_job", 1, 1024));
  if (p.has("nice")) s.nice = static_cast<int>(p.integer_in("nice", 0, 19));
  if (p.has("cache_folder")) {
    const std::filesystem::path c = p.text("cache_folder");
    if (c.empty()) p.fail("cache_folder", "a folder name");
    s.cache_folder = std::filesystem::absolute(c.is_absolute() ? c : config_dir / c);
  } else {
    s.cache_folder = recording_folder / "sim-points";
  }
  s.launcher = p.text_or("launcher", "");
  if (!s.launcher.empty() && s.launcher.find("{command}") == std::string::npos)
    p.fail("launcher", "a command template containing {command}, e.g. \"srun -n 1 -c {threads} {command}\"");
  if (p.has("timeout_s")) s.timeout_s = p.number_in("timeout_s", 0, 1e7, true);
  p.finish();
  // The case: first alone (a missing or malformed file is the case's fault), then with
  // the overrides (what fails now is an override).
  sim::SimCase c;
  try {
    c = sim::load_sim_case(s.case_file);
  } catch (const std::exception& e) {
    p.fail("case", std::string("a simulation case file (docs/sim-case.md), relative to the config's folder: ") + e.what());
  }
  if (!s.set.empty()) {
    try {
      c = sim::load_sim_case(s.case_file, s.set);
    } catch (const std::exception& e) {
      p.fail("set", std::string("\"key.path=value\" overrides of values the case has: ") + e.what());
    }
  }
  return s;
}

}  // namespace pdrig::app::server
