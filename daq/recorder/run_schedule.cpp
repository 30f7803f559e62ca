#include "daq/recorder/run_schedule.hpp"

#include <algorithm>
#include <cmath>

namespace pdrig::daq::recorder {

RunSchedule::RunSchedule(const RecorderConfig& c) : clock_(c.schedule_clock), runs_(c.schedule) {
  sensors_.resize(c.sensors.size());
  for (std::size_t i = 0; i < c.sensors.size(); ++i) {
    rate_hz_.push_back(c.sensors[i].sample_rate_hz);
    if (c.sensors[i].id == c.schedule_sensor) reference_ = i;
  }
  for (std::size_t r = 0; r < runs_.size(); ++r) {
    const ScheduledRun& run = runs_[r];
    for (std::size_t i = 0; i < c.sensors.size(); ++i) {
      if (run.command.sensor_id && *run.command.sensor_id != c.sensors[i].id) continue;
      sensors_[i].events.push_back({run.at_s, true, r});
      if (run.duration_s > 0) sensors_[i].events.push_back({run.at_s + run.duration_s, false, r});
    }
  }
  for (auto& s : sensors_) {  // stops before starts at the same time
    std::stable_sort(s.events.begin(), s.events.end(), [](const Event& a, const Event& b) {
      return a.t_s != b.t_s ? a.t_s < b.t_s : (!a.start && b.start);
    });
    pending_ += s.events.size();
  }
  started_ = std::chrono::steady_clock::now();
}

void RunSchedule::start_clock() { started_ = std::chrono::steady_clock::now(); }

void RunSchedule::on_first_frame(std::size_t sensor, std::uint64_t index, std::int64_t utc_ns) {
  Sensor& s = sensors_.at(sensor);
  s.have_first = true;
  s.first_index = index;
  s.first_utc_ns = utc_ns;
  if (clock_ == ScheduleClock::first_sample && sensor == reference_) {
    origin_utc_ns_ = utc_ns;
    origin_known_ = true;
  }
}

std::optional<std::int64_t> RunSchedule::next_index(std::size_t sensor) const {
  const Sensor& s = sensors_.at(sensor);
  if (clock_ != ScheduleClock::first_sample || s.next >= s.events.size()) return std::nullopt;
  if (!origin_known_ || !s.have_first) return std::nullopt;  // the reference sensor has sent nothing yet
  const double since_first_s = static_cast<double>(origin_utc_ns_ - s.first_utc_ns) * 1e-9 + s.events[s.next].t_s;
  return static_cast<std::int64_t>(s.first_index) +
         std::max<std::int64_t>(0, std::llround(since_first_s * rate_hz_[sensor]));
}

bool RunSchedule::due(std::size_t sensor) const {
  const Sensor& s = sensors_.at(sensor);
  if (clock_ != ScheduleClock::daemon_start || s.next >= s.events.size()) return false;
  const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  return s.events[s.next].t_s <= now_s;
}

const RunSchedule::Event& RunSchedule::pop(std::size_t sensor) {
  Sensor& s = sensors_.at(sensor);
  pending_--;
  return s.events.at(s.next++);
}

}  // namespace pdrig::daq::recorder
