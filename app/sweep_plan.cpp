#include "app/sweep_plan.hpp"

#include <algorithm>
#include <cmath>

#include "app/sim_session.hpp"
#include "config/params.hpp"

namespace pdrig::app {

SweepPlan make_point_plan(const sim::SimCase& c, const std::vector<std::pair<double, double>>& points,
                          const std::filesystem::path& dir) {
  SweepPlan plan;
  plan.dir = dir;
  plan.digest = case_digest(c.text);
  const PointStore store = plan.store();
  for (const auto& [rpm, phi] : points) {
    SweepPoint p;
    p.speed_rpm = rpm;
    p.filling_rate = phi;
    p.label = point_label(rpm, phi);
    p.file = store.file(rpm, phi);
    if (std::any_of(plan.points.begin(), plan.points.end(), [&](const SweepPoint& q) { return q.label == p.label; }))
      throw config::ConfigError("sweep: points " + p.label + " coincide at the label's resolution "
                                "(speeds to 1 rpm, fills to 0.01 %)");
    plan.points.push_back(p);
  }
  return plan;
}

SweepPlan make_sweep_plan(const sim::SimCase& c, std::vector<double> speeds, std::vector<double> fills,
                          const std::filesystem::path& dir) {
  bool baseline_added = false;
  if (std::find(fills.begin(), fills.end(), 0.0) == fills.end()) {
    fills.push_back(0.0);
    baseline_added = true;
  }
  for (auto* v : {&speeds, &fills}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  std::vector<std::pair<double, double>> points;
  for (double rpm : speeds)
    for (double phi : fills) points.emplace_back(rpm, phi);
  SweepPlan plan = make_point_plan(c, points, dir);
  plan.baseline_added = baseline_added;
  return plan;
}

std::vector<bool> finished_points(const SweepPlan& plan) {
  std::vector<bool> done(plan.points.size(), false);
  const PointStore store = plan.store();
  for (std::size_t i = 0; i < plan.points.size(); ++i)
    done[i] = store.has(plan.points[i].speed_rpm, plan.points[i].filling_rate);
  return done;
}

std::vector<sim::PointResult> merge_sweep(const SweepPlan& plan, const sim::SimCase& c, const std::filesystem::path& out) {
  const PointStore store = plan.store();
  std::vector<sim::PointResult> all;
  for (const auto& p : plan.points) all.push_back(store.load(p.speed_rpm, p.filling_rate));
  std::lock_guard lock(hdf5_mutex());
  write_sim_session(out, c, all, "pdrig sweep");
  return all;
}

}  // namespace pdrig::app
