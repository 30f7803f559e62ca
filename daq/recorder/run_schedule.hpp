#pragma once
// RunSchedule: the runs of a RecorderConfig's schedule as per-sensor start/stop events
// in time order (a stop before a start at the same time), and where each falls:
// - sample clock (first_sample): at the stream index t_s * rate after the reference
//   sensor's first frame; another sensor maps that instant through the UTC of its own
//   first frame, so every sensor starts a run at the same time, at an exact frame;
// - wall clock (daemon_start): t_s after start(), at each sensor's next frame.
// Recorder thread only, except pending() (atomic).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include "daq/recorder/recorder_config.hpp"

namespace pdrig::daq::recorder {

class RunSchedule {
 public:
  struct Event {
    double t_s;       ///< s after the schedule's origin
    bool start;       ///< else the stop of a run with duration_s
    std::size_t run;  ///< index in the config's schedule
  };

  explicit RunSchedule(const RecorderConfig& config);

  /// Starts the wall clock.
  void start_clock();
  /// A sensor's first recorded frame: stream index and UTC (the reference sensor's
  /// sets the sample clock's origin).
  void on_first_frame(std::size_t sensor, std::uint64_t index, std::int64_t utc_ns);
  /// Sample clock: stream index of the sensor's next event; nullopt when there is none
  /// or its origin is not known yet.
  std::optional<std::int64_t> next_index(std::size_t sensor) const;
  /// Wall clock: the sensor's next event is due now.
  bool due(std::size_t sensor) const;
  /// Takes the sensor's next event (there must be one).
  const Event& pop(std::size_t sensor);

  ScheduleClock clock() const { return clock_; }
  const ScheduledRun& run(std::size_t i) const { return runs_[i]; }
  std::uint64_t pending() const { return pending_.load(); }

 private:
  struct Sensor {
    std::vector<Event> events;
    std::size_t next = 0;
    bool have_first = false;
    std::uint64_t first_index = 0;
    std::int64_t first_utc_ns = 0;
  };
  ScheduleClock clock_;
  std::size_t reference_ = SIZE_MAX;  // sensor whose first frame is the sample clock's origin
  std::vector<ScheduledRun> runs_;
  std::vector<double> rate_hz_;
  std::vector<Sensor> sensors_;
  bool origin_known_ = false;
  std::int64_t origin_utc_ns_ = 0;
  std::chrono::steady_clock::time_point started_;
  std::atomic<std::uint64_t> pending_{0};
};

}  // namespace pdrig::daq::recorder
