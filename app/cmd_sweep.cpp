// pdrig sweep: the filling-rate study of a simulation case. Every speed x filling rate
// (plus the no-particle baseline) is a point; points run in parallel on the machine's
// cores, or one per rank under mpirun; each finished point is kept, so a restart skips
// it. The merged output is an ordinary simulated session: `pdrig analyze SWEEP.h5`
// gives the RMS table and the best filling rate per speed as for a measured session.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/sim_session.hpp"
#include "app/sweep_runner.hpp"

namespace pdrig::app {

namespace {

/// The damper's figure of merit beside the RMS table of pdrig analyze: mean dissipated
/// power over the recorded (whole-revolution) stretch, per filling rate and speed.
void print_dissipation_table(const std::vector<sim::PointResult>& all) {
  std::vector<double> speeds, fills;
  for (const auto& p : all) {
    if (std::find(speeds.begin(), speeds.end(), p.speed_rpm) == speeds.end()) speeds.push_back(p.speed_rpm);
    if (p.filling_rate > 0 && std::find(fills.begin(), fills.end(), p.filling_rate) == fills.end())
      fills.push_back(p.filling_rate);
  }
  if (fills.empty()) return;
  std::sort(fills.begin(), fills.end());
  std::printf("damper dissipated power [W] by filling rate (rows) and speed (columns)\n  filling rate");
  for (double s : speeds) std::printf("  %8.0f rpm", s);
  std::printf("\n");
  for (double f : fills) {
    std::printf("  %10.4g %%", f * 100);
    for (double s : speeds) {
      auto it = std::find_if(all.begin(), all.end(), [&](const auto& p) { return p.speed_rpm == s && p.filling_rate == f; });
      if (it == all.end()) std::printf("  %12s", "-");
      else std::printf("  %12.4g", it->dissipated_power_w());
    }
    std::printf("\n");
  }
}

}  // namespace

int run_sweep(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig sweep --config CASE.json [--fill F,F,...] [--speed-rpm N,N,...] --out SWEEP.h5\n"
      "                   [--set K.P=V ...] [--jobs N] [--threads-per-point T] [--points-dir DIR] [--quiet]\n"
      "       mpirun -np R pdrig sweep ...   (one point per rank at a time)\n\n"
      "Runs the filling-rate study of a simulation case: every speed x every filling rate,\n"
      "plus the no-particle baseline (fill 0) at each speed. Points run in parallel (--jobs\n"
      "points at once, each DEM on --threads-per-point OpenMP threads; default: one point per\n"
      "core). Each finished point is stored in the point folder (default SWEEP.h5.points/) and\n"
      "skipped when the sweep is restarted with the same case, so an interrupted sweep resumes.\n"
      "Under mpirun, rank 0 keeps the point store and the others send it their points (no\n"
      "shared folder needed). The output is a simulated session for pdrig analyze / report.\n"
      "Example:\n"
      "  pdrig sweep --config config/sim/quick.json --fill 0.6,0.7,0.8,0.85,0.9,0.95 \\\n"
      "              --speed-rpm 300,600,1000 --out sweep.h5 && pdrig analyze sweep.h5";
  po::options_description opts;
  add_case_options(opts);
  opts.add_options()
    ("out,o", po::value<std::string>(), "merged output session (.h5)")
    ("jobs,j", po::value<int>(), "points at once (default: cores / threads-per-point)")
    ("threads-per-point", po::value<int>()->default_value(1), "DEM OpenMP threads of each point")
    ("points-dir", po::value<std::string>(), "point store (default: OUT.points)")
    ("quiet,q", po::bool_switch(), "no progress output");
  auto vm = parse(argc, argv, usage, opts, {});
  if (!vm) return 0;
  if (!vm->count("out")) throw config::ConfigError("--out SWEEP.h5 is required");
  const std::filesystem::path out = (*vm)["out"].as<std::string>();

  const CasePoints cp = case_points_from(*vm);
  const sim::SimCase& c = cp.c;
  const std::vector<double>& speeds = cp.speeds_rpm;
  const std::vector<double>& fills = cp.filling_rates;

  SweepRunOptions ro;
  ro.threads_per_point = (*vm)["threads-per-point"].as<int>();
  if (ro.threads_per_point < 1) throw config::ConfigError("--threads-per-point: must be >= 1");
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  ro.jobs = vm->count("jobs") ? (*vm)["jobs"].as<int>() : std::max(1, cores / ro.threads_per_point);
  if (ro.jobs < 1) throw config::ConfigError("--jobs: must be >= 1");
  ro.progress = !(*vm)["quiet"].as<bool>();

  const std::filesystem::path dir =
      vm->count("points-dir") ? std::filesystem::path((*vm)["points-dir"].as<std::string>())
                              : std::filesystem::path(out.string() + ".points");
  SweepPlan plan = make_sweep_plan(c, speeds, fills, dir);
  std::filesystem::create_directories(dir);
  const auto wall0 = std::chrono::steady_clock::now();

  SweepFailures failures;
  if (launched_under_mpi()) {
    auto r = run_points_mpi(c, plan, ro);
    if (r.rank != 0) return 0;
    failures = std::move(r.failures);
  } else {
    const auto done = finished_points(plan);
    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < done.size(); ++i)
      if (!done[i]) todo.push_back(i);
    ro.jobs = std::min<int>(ro.jobs, std::max<std::size_t>(1, todo.size()));
    std::printf("pdrig sweep: %zu points%s, %zu already in %s, %zu to simulate, %d at once x %d DEM thread(s)\n",
                plan.points.size(), plan.baseline_added ? " (with the fill-0 baseline added)" : "", plan.points.size() - todo.size(),
                dir.string().c_str(), todo.size(), ro.jobs, ro.threads_per_point);
    std::fflush(stdout);
    failures = run_points_local(c, plan, todo, ro);
  }
  if (!failures.empty()) {
    std::string text = std::to_string(failures.size()) + " point(s) failed (finished points are kept in " +
                       dir.string() + "; rerun to retry):";
    for (const auto& f : failures) text += "\n  " + f;
    throw std::runtime_error(text);
  }
  const auto all = merge_sweep(plan, c, out);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  double simulated = 0, cpu = 0;
  for (const auto& p : all) {
    simulated += p.duration_s();
    cpu += p.wall_time_total_s;
  }
  print_dissipation_table(all);
  std::printf("wrote %s: %zu points, %.3g s recorded; %.1f s wall this time, %.1f s of point time in all "
              "(%.3g s per simulated s). Next: pdrig analyze %s\n",
              out.string().c_str(), all.size(), simulated, wall, cpu, cpu / simulated, out.string().c_str());
  return 0;
}

}  // namespace pdrig::app
