#pragma once
// SampleQueues: one FIFO per sensor between the threads that receive samples and the
// recorder thread, bounded in bytes per sensor (the producer asks would_overflow()
// before it pushes and holds a TCP sender back, or drops a UDP message and marks it).
// Thread-safe: one mutex for all queues, so the recorder takes a consistent cut.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "daq/stream/control.hpp"
#include "daq/stream/integrity.hpp"

namespace pdrig::daq::recorder {

/// What the recorder is asked to write for one sensor, in order.
struct QueueItem {
  enum class Kind { block, gap, command } kind = Kind::block;
  daq::stream::SampleBlock block;  ///< block
  std::int64_t lost_samples = 0;   ///< gap
  std::string reason;              ///< gap: one of stream::gap_reason_names
  daq::stream::RunCommand command; ///< command
  /// Queue accounting: the samples plus a fixed overhead per item.
  std::size_t bytes() const { return block.samples.size() * sizeof(float) + 64; }
};

class SampleQueues {
 public:
  SampleQueues(std::size_t sensors, std::size_t max_bytes_per_sensor);

  /// True if `more_bytes` would take the sensor's queue beyond its bound.
  bool would_overflow(std::size_t sensor, std::size_t more_bytes) const;
  std::size_t bytes(std::size_t sensor) const;
  void push(std::size_t sensor, QueueItem&& item);
  void push(std::size_t sensor, std::vector<QueueItem>&& items);
  /// Marks `frames` dropped at a full queue as udp_overrun: added to the marker at the
  /// back of the queue while that is one, so a long overrun stays one gap.
  void push_overrun(std::size_t sensor, std::int64_t frames);

  /// Recorder thread: waits up to `timeout` for an item (or stop()), then moves every
  /// queued item into work[sensor]. Returns true once stop() was called.
  bool take(std::vector<std::deque<QueueItem>>& work, std::chrono::milliseconds timeout);
  bool empty() const;
  void stop();

 private:
  bool any_locked() const;

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::deque<QueueItem>> queues_;
  std::vector<std::size_t> bytes_;
  std::size_t max_bytes_;
  bool stopping_ = false;
};

}  // namespace pdrig::daq::recorder
