// SimTwin's analyst thread: the figures of finished points, the analysis of closed
// measured runs (from a copy of the live file) and their comparisons with the points.
#include <unistd.h>

#include <chrono>

#include "app/server/sim_twin.hpp"
#include "app/server/steady_clock.hpp"
#include "daq/session_input.hpp"

namespace pdrig::app::server {

namespace fs = std::filesystem;
using nlohmann::json;

void SimTwin::analyse() {
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(250), [&] { return stopping_ || analyst_work_; });
      if (stopping_) return;
      analyst_work_ = false;
    }
    try {
      analyse_points_once();
      analyse_runs_once();
    } catch (const std::exception& e) {  // never let the analyst die
      log_.limited(Level::error, "sim-analyse", "sim", std::string("analysis: ") + e.what());
    }
  }
}

void SimTwin::analyse_points_once() {
  std::vector<std::size_t> todo;
  {
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < points_.size(); ++i)
      if (points_[i].state == State::done && !points_[i].figures) todo.push_back(i);
  }
  for (std::size_t i : todo) {
    double rpm, phi;
    {
      std::lock_guard lock(mutex_);
      rpm = points_[i].speed_rpm;
      phi = points_[i].filling_rate;
    }
    std::shared_ptr<const PointFigures> f;
    std::string error;
    try {
      std::lock_guard h5(hdf5_mutex());
      f = std::make_shared<const PointFigures>(analyse_point(store_.file(rpm, phi), cfg_.analysis, cfg_.live_nperseg));
    } catch (const std::exception& e) {
      error = std::string("cannot analyse the stored point: ") + e.what();
    }
    std::lock_guard lock(mutex_);
    if (f) {
      points_[i].figures = f;
      version_++;
    } else {
      set_state(points_[i], State::failed, error);
    }
  }
}

void SimTwin::analyse_runs_once() {
  const std::vector<std::size_t> todo = runs_due();
  if (!todo.empty()) measure_runs(todo);
  compare_runs();
}

// Closed runs with a point, not analysed yet, closed for two flush intervals (so the
// file holds all their samples).
std::vector<std::size_t> SimTwin::runs_due() const {
  std::vector<std::size_t> todo;
  std::lock_guard lock(mutex_);
  const double now = steady_s();
  for (std::size_t k = 0; k < runs_.size(); ++k) {
    const Run& r = runs_[k];
    if (r.point && r.closed_seen_s > 0 && !r.measured && r.measured_error.empty() &&
        now - r.closed_seen_s > 2 * cfg_.flush_interval_s + 0.1)
      todo.push_back(k);
  }
  return todo;
}

// One copy of the live file serves all the runs of `todo`; a run not in the file yet
// waits for the next round.
void SimTwin::measure_runs(const std::vector<std::size_t>& todo) {
  const fs::path live = acq_.session_file();
  const fs::path copy = fs::temp_directory_path() / ("pdrig-twin-" + std::to_string(::getpid()) + ".h5");
  fs::path source = live;
  struct Remove {
    fs::path p;
    ~Remove() {
      std::error_code ec;
      fs::remove(p, ec);
    }
  } remove_copy{copy};
  std::optional<daq::SessionInput> input;
  std::string error;
  try {
    if (acq_.snapshot_live_file(live, copy)) source = copy;
    std::lock_guard h5(hdf5_mutex());
    input = daq::open_session_input(source, daq::ImportOptions{}, daq::RunDefaults{});
  } catch (const std::exception& e) {
    error = e.what();
  }
  for (std::size_t k : todo) {
    json info;
    {
      std::lock_guard lock(mutex_);
      info = runs_[k].info;
    }
    std::optional<daq::RunResult> result;
    std::string why = error;
    if (input) {
      for (std::size_t j = 0; j < input->info.runs.size() && !result && why.empty(); ++j) {
        const auto& ri = input->info.runs[j];
        if (ri.label != info["label"] || ri.sensor_id != info["sensor_id"] || ri.first_sample != info["first_sample"])
          continue;
        try {
          std::lock_guard h5(hdf5_mutex());
          result = daq::analyze_run(*input, j, cfg_.analysis);
        } catch (const std::exception& e) {
          why = e.what();
        }
      }
      if (!result && why.empty()) continue;  // not in the file yet: next round
    }
    std::lock_guard lock(mutex_);
    if (result) runs_[k].measured = std::move(result);
    else runs_[k].measured_error = "cannot analyse the run: " + why;
    version_++;
  }
}

// Comparisons of analysed runs whose point is done and analysed.
void SimTwin::compare_runs() {
  std::lock_guard lock(mutex_);
  for (auto& r : runs_) {
    if (!r.measured || !r.comparison.is_null() || !r.point) continue;
    const auto& f = points_[*r.point].figures;
    if (!f) continue;
    try {
      r.comparison = comparison_json(*r.measured, f->report, compare_);
    } catch (const std::exception& e) {
      r.comparison = {{"error", e.what()}};
    }
    version_++;
  }
}

}  // namespace pdrig::app::server
