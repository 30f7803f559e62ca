#include "app/sweep_plan.hpp"

#include <algorithm>
#include <cmath>

#include "app/sim_session.hpp"
#include "config/params.hpp"

namespace pdrig::app {

SweepPlan make_sweep_plan(const sim::SimCase& c, std::vector<double> speeds, std::vector<double> fills,
                          const std::filesystem::path& dir) {
  SweepPlan plan;
  plan.dir = dir;
  plan.digest = case_digest(c.text);
  if (std::find(fills.begin(), fills.end(), 0.0) == fills.end()) {
    fills.push_back(0.0);
    plan.baseline_added = true;
  }
  for (auto* v : {&speeds, &fills}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  for (double rpm : speeds)
    for (double phi : fills) {
      SweepPoint p;
      p.speed_rpm = rpm;
      p.filling_rate = phi;
      p.label = point_label(rpm, phi);
      p.file = dir / (p.label + ".h5");
      if (std::any_of(plan.points.begin(), plan.points.end(), [&](const SweepPoint& q) { return q.label == p.label; }))
        throw config::ConfigError("sweep: points " + p.label + " coincide at the label's resolution "
                                  "(speeds to 1 rpm, fills to 0.01 %)");
      plan.points.push_back(p);
    }
  return plan;
}

std::vector<bool> finished_points(const SweepPlan& plan) {
  std::vector<bool> done(plan.points.size(), false);
  std::lock_guard lock(hdf5_mutex());
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    const SweepPoint& p = plan.points[i];
    if (!std::filesystem::exists(p.file)) continue;
    std::string digest;
    auto got = read_sim_session(p.file, &digest);
    if (digest != plan.digest)
      throw config::ConfigError(p.file.string() + ": simulated from a different case (digest " + digest + ", this case " +
                                plan.digest + "); remove " + plan.dir.string() + " to start over, or give --points-dir");
    if (got.size() != 1 || std::abs(got[0].speed_rpm - p.speed_rpm) > 1e-9 ||
        std::abs(got[0].filling_rate - p.filling_rate) > 1e-12)
      throw config::ConfigError(p.file.string() + ": does not hold the single point " + p.label);
    done[i] = true;
  }
  return done;
}

std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

void store_point(const SweepPlan& plan, std::size_t index, const sim::SimCase& c, const sim::PointResult& r) {
  std::lock_guard lock(hdf5_mutex());
  write_sim_session(plan.points.at(index).file, c, {r}, "pdrig sweep");
}

std::vector<sim::PointResult> merge_sweep(const SweepPlan& plan, const sim::SimCase& c, const std::filesystem::path& out) {
  std::lock_guard lock(hdf5_mutex());
  std::vector<sim::PointResult> all;
  for (const auto& p : plan.points) {
    auto got = read_sim_session(p.file);
    all.push_back(std::move(got.at(0)));
  }
  write_sim_session(out, c, all, "pdrig sweep");
  return all;
}

}  // namespace pdrig::app
