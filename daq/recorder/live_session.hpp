#pragma once
// LiveSession: one live session on disk, SESSION.h5 (RecordingWriter, live mode) and
// its journal SESSION.h5.journal (JournalWriter), the record of truth from which the
// HDF5 file can always be rebuilt (`pdrig recover`). Every flush:
//   1. refuses to start (FormatError "no space left ...") unless the disk and the
//      process's file size limit have room for all it will write;
//   2. appends the journal records queued since the last flush and fdatasync()s;
//   3. flushes the HDF5 file (rows, sync, then counts, sync).
// So the journal always holds at least what the HDF5 file counts, and a crash at any
// instant loses at most what arrived since the last flush. commit() closes the HDF5
// file cleanly (complete = 1), syncs it, and only then removes the journal.
// Test hook: the environment variable PDRIG_TEST_FLUSH_FAULT (docs/recording-format.md,
// "Test hooks") kills the process at a chosen point of the n-th flush that writes
// samples, or skips the space check. Not thread-safe (recorder thread).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "daq/recorder/journal_writer.hpp"
#include "daq/recording_writer.hpp"

namespace pdrig::daq::recorder {

/// SESSION.h5 -> SESSION.h5.journal
std::filesystem::path journal_path(const std::filesystem::path& session_file);

class LiveSession {
 public:
  /// Creates the journal, then the session file (neither may exist); session.sensors
  /// become the file's sensors, in order.
  LiveSession(const std::filesystem::path& file, const SessionInfo& session, double flush_interval_s);
  /// Without commit(): the files keep the state of the last flush (nothing is written,
  /// so the HDF5 file never counts a row the journal lacks).
  ~LiveSession();
  LiveSession(const LiveSession&) = delete;
  LiveSession& operator=(const LiveSession&) = delete;

  void append(std::size_t sensor, std::span<const float> frames);
  std::int64_t frames(std::size_t sensor) const { return writer_.frames(sensor); }
  void add_gap(std::size_t sensor, const Gap& g);
  std::size_t start_run(const RunInfo& r);
  void stop_run(std::size_t run, std::int64_t end_sample);
  void set_sensor_t0(std::size_t sensor, std::int64_t t0_utc_ns);
  std::int64_t buffered_frames() const { return writer_.buffered_frames(); }
  void flush();
  void commit();
  const std::filesystem::path& file() const { return writer_.target(); }

 private:
  struct Fault {
    std::string point;  // journal_torn | journal_synced | data_written | data_flushed | counts_written
    std::uint64_t flush = 0;  // n-th flush with samples (1-based); 0 = never
    bool skip_space_check = false;
  };
  static Fault fault_from_environment();
  void check_space() const;
  void maybe_kill(const char* point) const;

  std::filesystem::path folder_;
  JournalWriter journal_;
  RecordingWriter writer_;
  std::vector<std::size_t> axes_;
  std::vector<std::string> ids_;
  Fault fault_;
  std::uint64_t data_flushes_ = 0;  // flushes that wrote samples
  bool pending_samples_ = false;
  bool committed_ = false;
};

}  // namespace pdrig::daq::recorder
