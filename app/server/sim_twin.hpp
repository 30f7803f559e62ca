#pragma once
// The live twin of `pdrig serve` (docs/live-twin.md): the daemon's "simulation" config
// runs the coupled simulator on the test points (speed, filling rate) of the session
// and overlays simulated on measured figures.
//  - Points come from the schedule (queued at start, in schedule order), from runs
//    started for a point not yet simulated (queued at once, ahead of the others: the
//    current run's point first) and from POST /api/sim/points. Each point is simulated
//    once per case into the point store (app/point_store.hpp, simulation.cache_folder),
//    the same store and case digest as `pdrig sweep`, so either fills it for the other.
//  - Isolation: each point runs in a child process (`pdrig sim-point`, PointProcess) at
//    lower CPU priority, simulation.jobs at once, killed after timeout_s. A crash, an
//    out-of-memory kill, a hang or a bad case fails that point with the reason (retry
//    by queueing it again); stop() (SIGTERM) kills the running children, finished
//    points stay in the store.
//  - Acquisition never waits for the twin: the twin only reads Acquisition::status()
//    and copies of the live file (snapshot_live_file), on its own threads; the HTTP
//    handlers read the twin's state under its own mutex, held only to copy values.
// Threads: the supervisor (children, queue, run watching) and the analyst (point
// figures, measured-run analysis and comparisons, which read HDF5 files).
#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <vector>

#include "app/point_store.hpp"
#include "app/server/acquisition.hpp"
#include "app/server/daemon_config.hpp"
#include "app/server/log.hpp"
#include "app/server/point_figures.hpp"
#include "app/server/point_process.hpp"

namespace pdrig::app::server {

class SimTwin {
 public:
  /// Loads the case (with its overrides) and checks the cache folder: throws
  /// config::ConfigError naming the key (simulation.case, simulation.set,
  /// simulation.cache_folder). `pdrig_exe` is the binary the children run.
  SimTwin(const DaemonConfig& cfg, const Acquisition& acq, Logger& log, std::filesystem::path pdrig_exe);
  ~SimTwin();
  /// Queues the schedule's points and starts the threads.
  void start();
  /// Kills running children, joins the threads. Idempotent.
  void stop();

  /// GET /api/sim
  nlohmann::json state() const;
  /// GET /api/sim/point: nullopt when the point is not done (404).
  /// `why` receives the point's state when it is not done.
  std::optional<nlohmann::json> point(double speed_rpm, double filling_rate, std::string* why) const;
  /// POST /api/sim/points body {"points": [{"speed_rpm": .., "filling_rate": ..}, ...]}:
  /// queues them in order (a failed point is retried). Throws config::ConfigError.
  nlohmann::json queue_request(const std::string& body);
  /// Adds "simulated" (the overlay, or null) and "simulation" (why not, or the point's
  /// state) to one sensor's /api/live answer.
  void decorate_live(nlohmann::json& live) const;
  /// Adds "simulation" (summary) at the top and, per run, "simulation" (point state or
  /// why none) and "comparison" (finished runs with a done point; else null).
  void decorate_status(nlohmann::json& status) const;
  /// Grows by one at every point state change (server-sent event "sim").
  std::uint64_t version() const { return version_.load(); }
  /// The points of the store that pair with `session`'s runs, merged into `out` as one
  /// simulated session; false when none is done. For the served report.
  bool merged_points_for(const std::filesystem::path& session, const std::filesystem::path& out) const;

 private:
  enum class State { queued, running, done, failed };
  struct Point {
    double speed_rpm = 0, filling_rate = 0;
    State state = State::queued;
    std::string error;
    double progress = 0;            // 0..1
    double started_s = 0, finished_s = 0;  // steady clock
    std::unique_ptr<PointProcess> proc;
    std::shared_ptr<const PointFigures> figures;  // once analysed
    std::string origin;             // schedule | run | api | store
    bool timed_out = false;
  };
  struct Run {
    nlohmann::json info;            // from Acquisition::status()
    std::optional<std::size_t> point;
    std::string note;               // why no simulation
    std::optional<daq::RunResult> measured;  // analysed once closed
    std::string measured_error;
    nlohmann::json comparison;      // null until made
    double closed_seen_s = 0;       // steady time the run was first seen closed
  };

  void supervise();                 // supervisor thread
  void analyse();                   // analyst thread
  void watch_runs();                // supervisor: new runs -> points
  void launch_due();                // supervisor, mutex_ held
  void poll_children();             // supervisor
  std::size_t find_or_add(double rpm, double phi, const std::string& origin);  // mutex_ held
  void enqueue(std::size_t i, bool front);  // mutex_ held
  void set_state(Point& p, State s, const std::string& error = "");  // mutex_ held
  void analyse_points_once();       // analyst
  void analyse_runs_once();         // analyst: runs_due, measure_runs, compare_runs
  std::vector<std::size_t> runs_due() const;                // analyst
  void measure_runs(const std::vector<std::size_t>& todo);  // analyst
  void compare_runs();                                      // analyst
  nlohmann::json study_json() const;  // mutex_ held
  nlohmann::json point_state_json(const Point& p, double now_s) const;  // mutex_ held
  std::string point_note(std::size_t i) const;  // mutex_ held

  DaemonConfig cfg_;
  SimulationConfig sc_;
  const Acquisition& acq_;
  Logger& log_;
  std::filesystem::path exe_;
  sim::SimCase case_;
  PointStore store_;
  compare::CompareOptions compare_;

  mutable std::mutex mutex_;        // everything below
  std::condition_variable cv_;
  bool stopping_ = false;
  bool analyst_work_ = false;       // a point became done: the analyst wakes at once
  std::vector<Point> points_;
  std::deque<std::size_t> queue_;
  std::vector<Run> runs_;           // by status run index
  std::vector<double> finished_wall_s_;
  std::atomic<std::uint64_t> version_{0};
  std::thread supervisor_, analyst_;
};

}  // namespace pdrig::app::server
