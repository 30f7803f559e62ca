#pragma once
// Recorder: writes a live session (docs/recording-format.md, "Live recordings") from
// per-sensor queues of sample blocks, gap markers and run commands, on its own thread,
// so a slow disk never stalls the threads that receive the samples. It creates the
// session file at start(), writes whatever the queues hold and flushes at least every
// flush_interval_s; stop() drains the queues and closes the file cleanly.
// Runs come from commands (push_command) and from the config's schedule: on the
// sample clock at exact frames (a block is split there), on the wall clock at the
// sensor's next frame.
// The session file has a journal (daq/recorder/live_session.hpp) from which `pdrig
// recover` rebuilds it after a crash; at start the recorder names the cut sessions of
// its folder (those with a journal left) and how to recover them.
// Failure (folder not writable, disk full): logs, counts, closes the file as it is
// (valid up to its last flush; the journal stays) and goes on counting the samples it
// can no longer record; the producers are never blocked by it.
// Threading: push_*/would_overflow/queue_bytes from any producer thread; status
// getters from any thread; everything that touches the file on the recorder thread.

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "daq/recorder/recorder_config.hpp"
#include "daq/recorder/run_schedule.hpp"
#include "daq/recorder/sample_queue.hpp"
#include "daq/recorder/live_session.hpp"

namespace pdrig::daq::recorder {

class Recorder {
 public:
  Recorder(RecorderConfig config, LogFn log);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Starts the recorder thread, which creates the session file (a failure is logged
  /// and counted; the recorder then only counts what it cannot record).
  void start();
  /// Drains the queues into the file and closes it cleanly (complete = 1).
  void stop();

  // Producers. `sensor` is the index in config().sensors.
  bool would_overflow(std::size_t sensor, std::size_t more_bytes) const { return queues_.would_overflow(sensor, more_bytes); }
  std::size_t queue_bytes(std::size_t sensor) const { return queues_.bytes(sensor); }
  /// Queues what an IntegrityTracker produced (blocks and gap markers, in order).
  void push(std::size_t sensor, std::vector<daq::stream::TrackedItem>&& items);
  /// Frames dropped at a full queue: recorded as one udp_overrun gap.
  void push_overrun(std::size_t sensor, std::int64_t frames) { queues_.push_overrun(sensor, frames); }
  /// Run start/stop, applied at the sensor's next recorded frame.
  void push_command(std::size_t sensor, const daq::stream::RunCommand& c);

  struct RunRow {
    RunInfo info;   ///< sample_count as of the last flush while open
    bool open = true;
  };
  std::string session_file() const;
  /// "not started" | "recording" | "failed: <why>" | "closed"
  std::string state() const;
  std::vector<RunRow> runs() const;
  std::uint64_t recorded_frames(std::size_t sensor) const { return sensors_.at(sensor)->recorded.load(); }
  std::uint64_t gaps_recorded(std::size_t sensor, daq::stream::GapReason r) const {
    return sensors_.at(sensor)->gaps[static_cast<std::size_t>(r)].load();
  }
  std::uint64_t errors() const { return errors_.load(); }
  std::uint64_t bytes_written() const { return bytes_written_.load(); }
  std::uint64_t not_recorded_frames() const { return not_recorded_.load(); }
  std::uint64_t schedule_pending() const { return schedule_.pending(); }
  const RecorderConfig& config() const { return config_; }

  /// If `file` is the session file being recorded, copies it as of its last flush to
  /// `copy` (the recorder waits meanwhile; its queues absorb the pause) and returns
  /// true; false when `file` is not the live file or the recorder has closed it.
  bool snapshot_live_file(const std::filesystem::path& file, const std::filesystem::path& copy) const;

 private:
  struct Sensor {
    std::int64_t next_utc_ns = 0;          // UTC of the next frame
    bool have_t0 = false;
    std::optional<std::size_t> open_run;   // writer's run index
    std::size_t open_run_row = 0;          // row in runs_
    bool open_run_scheduled = false;       // started by the schedule
    std::atomic<std::uint64_t> recorded{0};
    std::array<std::atomic<std::uint64_t>, daq::stream::gap_reason_count> gaps{};
  };

  void main();
  void open_session();
  void report_cut_sessions();
  void write_items(std::size_t sensor, std::deque<QueueItem>& items);
  void write_item(std::size_t sensor, QueueItem& item);
  void write_block(std::size_t sensor, const daq::stream::SampleBlock& block);
  void write_gap(std::size_t sensor, const QueueItem& gap);
  void apply_command(std::size_t sensor, const daq::stream::RunCommand& c, std::int64_t at, bool scheduled = false);
  void apply_scheduled(std::size_t sensor, std::int64_t at);
  void apply_due_wall_clock_runs(std::size_t sensor);
  void flush();
  void close_session();
  void update_open_runs(bool closing);
  void note_file_size();
  void fail(std::string what);

  RecorderConfig config_;
  LogFn log_;
  SampleQueues queues_;
  RunSchedule schedule_;
  std::vector<std::unique_ptr<Sensor>> sensors_;
  std::thread thread_;

  mutable std::mutex state_mutex_;  // session_file_, state_, runs_
  std::string session_file_;
  std::string state_ = "not started";
  std::vector<RunRow> runs_;

  // Held by the recorder thread around every call that touches the live file (create,
  // flush, close) and by snapshot_live_file(), so a copy is never taken mid-flush.
  mutable std::mutex file_mutex_;
  std::unique_ptr<LiveSession> writer_;  // recorder thread; null once failed
  bool writer_open_ = false;                 // guarded by file_mutex_
  std::chrono::steady_clock::time_point last_flush_;

  std::atomic<std::uint64_t> errors_{0}, bytes_written_{0}, not_recorded_{0};
};

}  // namespace pdrig::daq::recorder
