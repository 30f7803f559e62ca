#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

#include "app/progress.hpp"
#include "app/sim_session.hpp"
#include "app/sweep_runner.hpp"

namespace pdrig::app {

bool launched_under_mpi() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(var); v && std::atoi(v) > 1) return true;
  return false;
}

SweepFailures run_points_local(const sim::SimCase& c, const SweepPlan& plan, const std::vector<std::size_t>& todo,
                               const SweepRunOptions& o) {
  std::mutex m;  // guards everything below, and stdout
  SweepFailures failures;
  std::size_t finished = 0;
  std::vector<std::string> running(static_cast<std::size_t>(o.jobs));
  Progress progress(o.progress);
  const auto wall0 = std::chrono::steady_clock::now();
  std::atomic<std::size_t> next{0};

  auto show = [&] {  // with m held
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::string line = "points " + std::to_string(finished) + "/" + std::to_string(todo.size()) + " (" +
                       std::to_string(static_cast<long>(wall)) + " s)";
    for (const auto& r : running)
      if (!r.empty()) line += " | " + r;
    progress.update(line);
  };
  auto worker = [&](std::size_t slot) {
    for (;;) {
      const std::size_t k = next++;
      if (k >= todo.size()) return;
      const SweepPoint& p = plan.points[todo[k]];
      auto report = [&](double t, double total) {
        char text[96];
        std::snprintf(text, sizeof text, "%s %.3f/%.3f s", p.label.c_str(), t, total);
        std::lock_guard lock(m);
        running[slot] = text;
        show();
      };
      try {
        sim::PointResult r = sim::simulate_point(c, p.speed_rpm, p.filling_rate, o.threads_per_point, report);
        plan.store().store(c, r, "pdrig sweep");
        std::lock_guard lock(m);
        ++finished;
        running[slot].clear();
        progress.done();
        print_point_summary(r);
        std::fflush(stdout);
      } catch (const std::exception& e) {
        std::lock_guard lock(m);
        failures.push_back(p.label + ": " + e.what());
        running[slot].clear();
        progress.done();
        std::fprintf(stderr, "pdrig sweep: point %s failed: %s\n", p.label.c_str(), e.what());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < o.jobs; ++j) pool.emplace_back(worker, static_cast<std::size_t>(j));
  for (auto& t : pool) t.join();
  progress.done();
  return failures;
}

}  // namespace pdrig::app
