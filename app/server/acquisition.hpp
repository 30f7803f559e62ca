#pragma once
// Acquisition: the daemon's StreamSink. Checks each decoded message against the
// configured sensors, runs the per-sensor IntegrityTracker, feeds the live analysis and
// queues samples, gap markers and run commands per sensor (bounded in bytes) for the
// recorder thread, which appends them to one live HDF5 session file and flushes at
// least every flush_interval_s. Nothing is dropped silently: TCP senders are held back
// when a queue is full; UDP messages that find it full are counted and recorded as a
// udp_overrun gap.
// Threading: offer()/on_*() run on the stream io thread; command(), status(),
// metrics() and live() on the HTTP thread; the recorder on its own thread. If the
// recorder fails (unwritable folder, disk full) it logs, counts and closes the file
// as incomplete; acquisition and live analysis keep running. Runs from the config's
// schedule are started and stopped by the recorder thread: on the sample clock at
// exact frames (a block is split there), on the wall clock at the next frame.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/server/daemon_config.hpp"
#include "app/server/log.hpp"
#include "daq/recording_writer.hpp"
#include "daq/stream/control.hpp"
#include "daq/stream/integrity.hpp"
#include "daq/stream/live_analysis.hpp"
#include "daq/stream/stream_listener.hpp"

namespace pdrig::app::server {

class Acquisition final : public daq::stream::StreamSink {
 public:
  Acquisition(DaemonConfig config, Logger& log);
  ~Acquisition() override;

  /// Creates the session file and starts the recorder thread. A failure is logged
  /// and counted; acquisition runs on without recording.
  void start();
  /// Records the blocks the reorder windows still hold, drains the queues into the
  /// file and closes it cleanly (complete = 1). Call after the stream io thread ended.
  void stop();
  /// Stream io thread, periodically: records UDP blocks held longer than
  /// udp_reorder_hold_s for a predecessor that did not come, behind a sequence_gap.
  void poll_streams();

  daq::stream::Admit offer(daq::stream::Frame& frame, std::uint64_t connection, const std::string& peer,
                           bool datagram) override;
  void on_malformed(const std::string& peer, const std::string& error) override;
  void on_connection(std::uint64_t connection, const std::string& peer, bool opened) override;

  /// Run start/stop from the API; no sensor_id = every sensor. Throws
  /// config::ConfigError for an unknown sensor.
  nlohmann::json command(const daq::stream::RunCommand& c);
  nlohmann::json status() const;
  std::string metrics() const;
  /// Live snapshot of one sensor; throws config::ConfigError for an unknown id.
  nlohmann::json live(const std::string& sensor_id, std::size_t trace_frames, std::size_t max_bins) const;
  void count_api_error() { api_errors_++; }
  std::string session_file() const;
  const DaemonConfig& config() const { return config_; }
  /// If `file` is the session file being recorded, copies it as of its last flush to
  /// `copy` (the recorder waits meanwhile; its queues absorb the pause) and returns
  /// true; false when `file` is not the live file or the recorder has closed it.
  bool snapshot_live_file(const std::filesystem::path& file, const std::filesystem::path& copy) const;

 private:
  struct Item {
    enum class Kind { block, gap, command } kind = Kind::block;
    daq::stream::SampleBlock block;
    std::int64_t lost_samples = 0;
    std::string reason;
    daq::stream::RunCommand command;
    std::size_t bytes() const { return block.samples.size() * sizeof(float) + 64; }
  };
  struct Sensor;
  struct SchedEvent {
    double t_s;        // s after the schedule's origin
    bool start;        // else the stop of a run with duration_s
    std::size_t run;   // index in config_.schedule
  };
  struct RunRow {
    daq::RunInfo info;
    bool open = true;
  };

  void push_items(Sensor& s, std::vector<daq::stream::TrackedItem>& items);
  // What the tracker gave for one message (or a release): queued, or dropped and
  // marked udp_overrun when `full`; logs the tracker's lines, updates the statistics.
  void deliver(Sensor& s, std::vector<daq::stream::TrackedItem>& items, const std::vector<std::string>& lines,
               bool full, const std::string& peer);
  void end_streams();  // stop(): releases every reorder window
  void push(Sensor& s, Item&& item);  // caller holds mutex_
  void recorder_main();
  // Recorder thread: run start/stop at frame `at` of the sensor (a start ends an open run).
  void apply_command(daq::RecordingWriter& writer, Sensor& s, const daq::stream::RunCommand& c, std::int64_t at,
                     bool scheduled = false);
  void apply_scheduled(daq::RecordingWriter& writer, Sensor& s, std::int64_t at);
  /// Sample clock: stream index of the sensor's frame at t_s after the schedule's origin.
  std::optional<std::int64_t> schedule_index(const Sensor& s, double t_s) const;
  Sensor* find(const std::string& id) const;

  DaemonConfig config_;
  Logger& log_;
  std::vector<std::unique_ptr<Sensor>> sensors_;

  mutable std::mutex mutex_;  // queues, runs_, session_file_, recorder state
  std::condition_variable cv_;
  bool stopping_ = false;
  std::thread recorder_;
  std::string session_file_;
  std::string recorder_state_ = "not started";  // recording | failed: ... | closed
  std::vector<RunRow> runs_;
  // Held by the recorder around every HDF5 call on the live file (create, flush,
  // commit, close) and by snapshot_live_file(), so a copy is never taken mid-flush.
  mutable std::mutex file_mutex_;
  bool writer_open_ = false;  // guarded by file_mutex_
  // Schedule (recorder thread): origin of the sample clock, start of the wall clock.
  std::int64_t schedule_origin_utc_ns_ = 0;
  bool schedule_origin_known_ = false;
  std::chrono::steady_clock::time_point started_;
  std::atomic<std::uint64_t> schedule_pending_{0};

  std::atomic<std::uint64_t> malformed_{0}, unknown_sensor_{0}, rejected_{0}, connections_total_{0},
      connected_{0}, api_errors_{0}, recorder_errors_{0}, bytes_written_{0}, not_recorded_samples_{0},
      control_errors_{0};
};

}  // namespace pdrig::app::server
