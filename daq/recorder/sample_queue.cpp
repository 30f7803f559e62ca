#include "daq/recorder/sample_queue.hpp"

namespace pdrig::daq::recorder {

SampleQueues::SampleQueues(std::size_t sensors, std::size_t max_bytes_per_sensor)
    : queues_(sensors), bytes_(sensors, 0), max_bytes_(max_bytes_per_sensor) {}

bool SampleQueues::would_overflow(std::size_t sensor, std::size_t more_bytes) const {
  std::lock_guard lock(mutex_);
  return bytes_.at(sensor) + more_bytes > max_bytes_;
}

std::size_t SampleQueues::bytes(std::size_t sensor) const {
  std::lock_guard lock(mutex_);
  return bytes_.at(sensor);
}

void SampleQueues::push(std::size_t sensor, QueueItem&& item) {
  {
    std::lock_guard lock(mutex_);
    bytes_.at(sensor) += item.bytes();
    queues_[sensor].push_back(std::move(item));
  }
  cv_.notify_one();
}

void SampleQueues::push(std::size_t sensor, std::vector<QueueItem>&& items) {
  {
    std::lock_guard lock(mutex_);
    for (auto& it : items) {
      bytes_.at(sensor) += it.bytes();
      queues_[sensor].push_back(std::move(it));
    }
  }
  cv_.notify_one();
}

void SampleQueues::push_overrun(std::size_t sensor, std::int64_t frames) {
  const char* reason = daq::stream::gap_reason_name(daq::stream::GapReason::udp_overrun);
  {
    std::lock_guard lock(mutex_);
    auto& q = queues_.at(sensor);
    if (!q.empty() && q.back().kind == QueueItem::Kind::gap && q.back().reason == reason) {
      q.back().lost_samples += frames;
    } else {
      QueueItem g;
      g.kind = QueueItem::Kind::gap;
      g.lost_samples = frames;
      g.reason = reason;
      bytes_[sensor] += g.bytes();
      q.push_back(std::move(g));
    }
  }
  cv_.notify_one();
}

bool SampleQueues::any_locked() const {
  for (const auto& q : queues_)
    if (!q.empty()) return true;
  return false;
}

bool SampleQueues::take(std::vector<std::deque<QueueItem>>& work, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  cv_.wait_for(lock, timeout, [&] { return stopping_ || any_locked(); });
  for (std::size_t i = 0; i < queues_.size(); ++i) {
    work[i].swap(queues_[i]);
    bytes_[i] = 0;
  }
  return stopping_;
}

bool SampleQueues::empty() const {
  std::lock_guard lock(mutex_);
  return !any_locked();
}

void SampleQueues::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
}

}  // namespace pdrig::daq::recorder
