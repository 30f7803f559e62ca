// pdrig sim: runs a simulation case (sim/case) and writes a simulated session in the
// recording format of measured ones (source = simulated), one run per speed and filling
// rate, one after another. `pdrig sweep` runs the same points in parallel.
#include <chrono>
#include <cstdio>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "app/sim_session.hpp"
#include "sim/case/sim_case.hpp"

namespace pdrig::app {

int run_sim(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig sim --config CASE.json [--speed-rpm N[,N...]] [--fill F[,F...]] [--set K.P=V ...] --out SIM.h5\n\n"
      "Simulates the case's gear pair (lumped Kahraman-Singh model: time-varying mesh\n"
      "stiffness, transmission error, backlash, bearings on a lumped housing) and writes a\n"
      "simulated session with two three-axis sensors, the bearing-cap accelerometer\n"
      "(sim-bearing-cap, on the housing) and the sensor gear's centre (sim-gear-centre),\n"
      "one run per speed and filling rate, one after another (pdrig sweep runs them in\n"
      "parallel). With a \"damper\" object in the case, runs with particles couple the gear\n"
      "model with the DEM particle damper; with a \"flexible_body\", the FE driver body is\n"
      "in the loop (two way by default, docs/flexible-body.md). DEM threads:\n"
      "OMP_NUM_THREADS. Examples:\n"
      "  pdrig sim --config config/sim/gear-baseline.json --out sim.h5\n"
      "  pdrig sim --config config/sim/quick.json --fill 0,0.88 --speed-rpm 300 --out sim.h5";
  po::options_description opts;
  add_case_options(opts);
  opts.add_options()
    ("out,o", po::value<std::string>(), "output session (.h5)")
    ("quiet,q", po::bool_switch(), "no progress output");
  auto vm = parse(argc, argv, usage, opts, {});
  if (!vm) return 0;
  if (!vm->count("out")) throw config::ConfigError("--out SIM.h5 is required");

  const CasePoints cp = case_points_from(*vm);
  const sim::SimCase& c = cp.c;
  const std::vector<double>& speeds = cp.speeds_rpm;
  const std::vector<double>& fills = cp.filling_rates;

  Progress progress(!(*vm)["quiet"].as<bool>());
  const auto wall0 = std::chrono::steady_clock::now();
  std::vector<sim::PointResult> points;
  const std::size_t total = speeds.size() * fills.size();
  for (double rpm : speeds)
    for (double phi : fills) {
      const std::size_t index = points.size() + 1;
      auto show = [&](double t, double of) {
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        char line[200];
        std::snprintf(line, sizeof line, "run %zu/%zu (%s): %.3f / %.3f s simulated, %.1f s wall", index, total,
                      point_label(rpm, phi).c_str(), t, of, wall);
        progress.update(line);
      };
      points.push_back(sim::simulate_point(c, rpm, phi, 0, show));
      progress.done();
      print_point_summary(points.back());
    }
  const std::string out = (*vm)["out"].as<std::string>();
  write_sim_session(out, c, points, "pdrig sim");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  double simulated = 0;
  for (const auto& p : points) simulated += p.duration_s();
  std::printf("wrote %s: %zu simulated run(s), %.3g s recorded at %g Hz, in %.1f s wall (%.3g s wall per simulated s)\n",
              out.c_str(), points.size(), simulated, c.output.sample_rate_hz, wall, wall / simulated);
  return 0;
}

}  // namespace pdrig::app
