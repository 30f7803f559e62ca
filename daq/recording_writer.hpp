#pragma once
// RecordingWriter: writes one bench session to an HDF5 file in the layout of
// docs/recording-format.md. Samples are appended in blocks to chunked, compressed
// float32 datasets of shape [frames, axes]; runs and gaps are tables written at
// commit(). Writing is atomic: everything goes to a hidden sibling file that is
// renamed onto the target only by commit(), so a failed or interrupted write never
// leaves a half-written output. Not thread-safe: one writer per thread.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include "daq/session.hpp"

namespace pdrig::daq {

class RecordingWriter {
 public:
  /// Opens a temporary file next to `target`; session.sensors/runs/gaps are
  /// ignored here (add them with add_sensor/add_run/add_gap).
  RecordingWriter(std::filesystem::path target, const SessionInfo& session);
  ~RecordingWriter();  // without commit(): closes and deletes the temporary file
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Adds a sensor (its id names the HDF5 group: letters, digits, '.', '_', '-').
  /// Returns the index used by append() and add_gap().
  std::size_t add_sensor(const SensorInfo& sensor);
  /// Appends whole frames (axes.size() floats each, interleaved).
  void append(std::size_t sensor, std::span<const float> frames);
  /// Frames appended so far to a sensor.
  std::int64_t frames(std::size_t sensor) const;
  void add_gap(std::size_t sensor, const Gap& gap);
  /// Run sample ranges must lie inside the sensor's frames at commit().
  void add_run(const RunInfo& run);
  /// Writes buffered samples to the file and flushes HDF5 metadata.
  void flush();
  /// Writes runs and gaps, closes, fsyncs and renames onto the target.
  void commit();

  const std::filesystem::path& target() const { return target_; }

 private:
  struct Impl;
  std::filesystem::path target_;
  std::unique_ptr<Impl> impl_;
};

/// Writes a whole session from a set of already-loaded per-sensor sample arrays;
/// convenient for tests and small files.
void write_recording(const std::filesystem::path& target, const SessionInfo& session,
                     const std::vector<std::vector<float>>& samples_per_sensor);

/// Current UTC time in ns since the Unix epoch.
std::int64_t utc_now_ns();
/// ISO 8601 with nanoseconds and a Z suffix, e.g. "2026-12-12T07:47:00.000000000Z".
std::string format_utc(std::int64_t utc_ns);

}  // namespace pdrig::daq
