// pdrig sim-point: simulates one point (speed, filling rate) of a case into a point
// store (app/point_store.hpp). The daemon's live twin (app/server/sim_twin.hpp) runs
// it as a supervised child process, so a simulator crash, hang or out-of-memory kill
// never touches acquisition; it is usable by hand or under a cluster launcher too.
// Progress goes to stdout as lines "progress SIMULATED_S TOTAL_S" (at most ~5 per s),
// then "stored FILE"; errors to stderr, exit status 1.
#include <chrono>
#include <cstdio>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/point_store.hpp"
#include "app/sim_session.hpp"
#include "sim/case/sim_case.hpp"

namespace pdrig::app {

int run_sim_point(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig sim-point --config CASE.json [--set K.P=V ...] --speed-rpm N --fill F --points-dir DIR\n"
      "                       [--threads T]\n\n"
      "Simulates one point of a case and writes it into the point store DIR as\n"
      "DIR/<speed>rpm-<fill>%.h5 (atomically; the same store as pdrig sweep --points-dir and\n"
      "pdrig serve's simulation.cache_folder). A point already in the store is not simulated\n"
      "again. Prints \"progress SIMULATED_S TOTAL_S\" lines, then \"stored FILE\". pdrig serve\n"
      "runs it in a child process for each point of its live twin (docs/live-twin.md).\n"
      "Example:\n"
      "  pdrig sim-point --config config/sim/quick.json --speed-rpm 300 --fill 0.88 --points-dir cache";
  po::options_description opts;
  add_case_options(opts);
  opts.add_options()
    ("points-dir", po::value<std::string>(), "point store folder (created if missing)")
    ("threads", po::value<int>()->default_value(1), "DEM OpenMP threads");
  auto vm = parse(argc, argv, usage, opts, {});
  if (!vm) return 0;
  if (!vm->count("points-dir")) throw config::ConfigError("--points-dir DIR is required");
  const CasePoints cp = case_points_from(*vm);
  if (cp.speeds_rpm.size() != 1 || cp.filling_rates.size() != 1)
    throw config::ConfigError("--speed-rpm and --fill: expected exactly one speed and one filling rate");
  const int threads = (*vm)["threads"].as<int>();
  if (threads < 1) throw config::ConfigError("--threads " + std::to_string(threads) + ": must be >= 1");
  const double rpm = cp.speeds_rpm[0], phi = cp.filling_rates[0];
  const std::filesystem::path dir = (*vm)["points-dir"].as<std::string>();
  std::filesystem::create_directories(dir);
  const PointStore store(dir, case_digest(cp.c.text));
  if (!store.has(rpm, phi)) {
    auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    const auto r = sim::simulate_point(cp.c, rpm, phi, threads, [&](double t, double total) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last < std::chrono::milliseconds(200)) return;
      last = now;
      std::printf("progress %.6g %.6g\n", t, total);
      std::fflush(stdout);
    });
    store.store(cp.c, r, "pdrig serve (live twin)");
  }
  std::printf("stored %s\n", store.file(rpm, phi).string().c_str());
  return 0;
}

}  // namespace pdrig::app
