#include "app/server/acquisition.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "config/params.hpp"
#include "config/version.hpp"
#include "daq/recording_writer.hpp"

namespace pdrig::app::server {

namespace fs = std::filesystem;
using daq::stream::Admit;
using daq::stream::Frame;
using daq::stream::FrameKind;
using daq::stream::RunCommand;
using nlohmann::json;

struct Acquisition::Sensor {
  daq::SensorInfo info;
  std::size_t index = 0;
  // stream io thread only
  std::unique_ptr<daq::stream::IntegrityTracker> tracker;
  std::uint64_t last_connection = 0;
  double held_since_s = 0;  // steady time the tracker started holding blocks (0: none held)
  // guarded by Acquisition::mutex_
  std::deque<Item> queue;
  std::size_t queue_bytes = 0;
  // recorder thread only
  std::int64_t next_utc_ns = 0;
  bool have_t0 = false;
  std::uint64_t first_index = 0;  // stream index and UTC of the first recorded frame
  std::int64_t first_utc_ns = 0;
  std::optional<std::size_t> open_run;  // writer's run index
  std::size_t open_run_row = 0;         // row in runs_
  bool open_run_scheduled = false;      // started by the schedule
  std::vector<SchedEvent> sched;        // this sensor's schedule, in time order
  std::size_t sched_next = 0;
  // statistics, any thread
  std::atomic<std::uint64_t> frames_in{0}, messages{0}, recorded{0}, overrun_samples{0}, connections{0};
  std::atomic<std::uint64_t> gaps_by_reason[6] = {};
  mutable std::mutex stats_mutex;  // tracker counters copy + rate estimate
  daq::stream::IntegrityCounters counters;
  std::deque<std::pair<double, std::uint64_t>> rate_points;  // (steady s, frames_in)
  std::unique_ptr<daq::stream::LiveAnalysis> live;
};

namespace {

const char* const gap_reasons[6] = {"sequence_gap", "udp_overrun", "duplicate", "reordered", "rate_mismatch",
                                    "source_gap"};
std::size_t reason_index(const std::string& r) {
  for (std::size_t i = 0; i < 6; ++i)
    if (r == gap_reasons[i]) return i;
  return 0;
}

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json run_json(const daq::RunInfo& r, bool open, std::size_t index) {
  return {{"index", index},
          {"label", r.label},
          {"sensor_id", r.sensor_id},
          {"speed_rpm", num(r.speed_rpm)},
          {"filling_rate", num(r.filling_rate)},
          {"particle_material", r.particle_material},
          {"particle_diameter_m", num(r.particle_diameter_m)},
          {"first_sample", r.first_sample},
          {"sample_count", r.sample_count},
          {"start_utc_ns", r.start_utc_ns},
          {"open", open}};
}

}  // namespace

Acquisition::Acquisition(DaemonConfig config, Logger& log) : config_(std::move(config)), log_(log) {
  for (std::size_t i = 0; i < config_.sensors.size(); ++i) {
    auto s = std::make_unique<Sensor>();
    s->info = config_.sensors[i];
    s->index = i;
    s->live = std::make_unique<daq::stream::LiveAnalysis>(s->info.sample_rate_hz, s->info.axes.size(),
                                                          config_.live_history_s, config_.live_rms_window_s,
                                                          config_.live_nperseg);
    sensors_.push_back(std::move(s));
  }
  for (std::size_t r = 0; r < config_.schedule.size(); ++r) {
    const ScheduledRun& run = config_.schedule[r];
    for (auto& s : sensors_) {
      if (run.command.sensor_id && *run.command.sensor_id != s->info.id) continue;
      s->sched.push_back({run.at_s, true, r});
      if (run.duration_s > 0) s->sched.push_back({run.at_s + run.duration_s, false, r});
    }
  }
  for (auto& s : sensors_) {  // stops before starts at the same time
    std::stable_sort(s->sched.begin(), s->sched.end(), [](const SchedEvent& a, const SchedEvent& b) {
      return a.t_s != b.t_s ? a.t_s < b.t_s : (!a.start && b.start);
    });
    schedule_pending_ += s->sched.size();
  }
}

Acquisition::~Acquisition() { stop(); }

Acquisition::Sensor* Acquisition::find(const std::string& id) const {
  for (const auto& s : sensors_)
    if (s->info.id == id) return s.get();
  return nullptr;
}

std::string Acquisition::session_file() const {
  std::lock_guard lock(mutex_);
  return session_file_;
}

void Acquisition::start() {
  started_ = std::chrono::steady_clock::now();
  recorder_ = std::thread([this] { recorder_main(); });
}

void Acquisition::stop() {
  end_streams();
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && !recorder_.joinable()) return;
    stopping_ = true;
  }
  cv_.notify_all();
  if (recorder_.joinable()) recorder_.join();
}

void Acquisition::push(Sensor& s, Item&& item) {
  s.queue_bytes += item.bytes();
  s.queue.push_back(std::move(item));
}

void Acquisition::push_items(Sensor& s, std::vector<daq::stream::TrackedItem>& items) {
  std::lock_guard lock(mutex_);
  for (auto& t : items) {
    Item it;
    if (t.is_gap) {
      it.kind = Item::Kind::gap;
      it.lost_samples = t.lost_samples;
      it.reason = t.reason;
    } else {
      it.block = std::move(t.block);
    }
    push(s, std::move(it));
  }
  cv_.notify_one();
}

Admit Acquisition::offer(Frame& f, std::uint64_t connection, const std::string& peer, bool datagram) {
  Sensor* s = find(f.sensor_id);
  if (!s) {
    unknown_sensor_++;
    log_.limited(Level::warn, "unknown:" + f.sensor_id, "stream",
                 peer + ": message from unknown sensor '" + f.sensor_id + "' rejected (not in the config's sensors)");
    return Admit::rejected;
  }
  if (f.kind == FrameKind::control) {
    try {
      RunCommand c = daq::stream::parse_run_command(f.control_json, peer + " control message");
      c.sensor_id = s->info.id;
      Item it;
      it.kind = Item::Kind::command;
      it.command = c;
      std::lock_guard lock(mutex_);
      push(*s, std::move(it));
      cv_.notify_one();
      log_.log(Level::info, "stream", peer + ": run " + (c.action == RunCommand::Action::start ? "start '" + c.label + "'" : "stop") +
                                          " for " + s->info.id);
    } catch (const std::exception& e) {
      control_errors_++;
      log_.limited(Level::warn, "control:" + peer, "stream", e.what());
    }
    return Admit::accepted;
  }
  if (f.axes != s->info.axes.size()) {
    rejected_++;
    log_.limited(Level::warn, "axes:" + s->info.id, "stream",
                 peer + ": sensor " + s->info.id + " sent " + std::to_string(f.axes) + " axes, configured " +
                     std::to_string(s->info.axes.size()) + "; message rejected");
    return Admit::rejected;
  }
  const std::size_t n = f.frames();
  bool full;
  {
    std::lock_guard lock(mutex_);
    full = s->queue_bytes + n * f.axes * sizeof(float) > config_.queue_bytes_per_sensor;
  }
  if (full && !datagram) return Admit::full;  // TCP: the connection waits (backpressure)
  s->messages++;
  s->frames_in += n;
  if (!s->tracker || (connection != s->last_connection && connection != 0 &&
                      f.first_sample_index < s->tracker->expected_index())) {
    std::vector<daq::stream::TrackedItem> marker;
    if (s->tracker) {  // a sender restarted its stream: new numbering, mark the seam
      daq::stream::TrackedItem g;
      g.is_gap = true;
      g.reason = "source_gap";
      marker.push_back(std::move(g));
      log_.log(Level::warn, "stream", peer + ": sensor " + s->info.id + " restarted its sample numbering at " +
                                          std::to_string(f.first_sample_index) + "; marked as source_gap");
    }
    s->tracker = std::make_unique<daq::stream::IntegrityTracker>(s->info.sample_rate_hz, s->info.axes.size(),
                                                                 datagram ? config_.udp_reorder_window : 0);
    if (!marker.empty()) push_items(*s, marker);
  }
  s->last_connection = connection;
  daq::stream::SampleBlock b;
  b.first_sample_index = f.first_sample_index;
  b.first_sample_utc_ns = f.first_sample_utc_ns;
  b.sample_rate_hz = f.sample_rate_hz;
  b.samples = std::move(f.samples);
  std::vector<daq::stream::TrackedItem> items;
  std::vector<std::string> lines;
  s->tracker->push(std::move(b), items, lines);
  deliver(*s, items, lines, full, peer);
  return full ? Admit::rejected : Admit::accepted;
}

void Acquisition::deliver(Sensor& s, std::vector<daq::stream::TrackedItem>& items, const std::vector<std::string>& lines,
                          bool full, const std::string& peer) {
  for (const auto& l : lines) log_.limited(Level::warn, "integrity:" + s.info.id, "integrity", s.info.id + ": " + l);
  const double t = steady_s();
  if (s.tracker->held_blocks() == 0)
    s.held_since_s = 0;
  else if (s.held_since_s == 0)
    s.held_since_s = t;
  {
    std::lock_guard st(s.stats_mutex);
    s.counters = s.tracker->counters();
    if (s.rate_points.empty() || t - s.rate_points.back().first > 0.1) s.rate_points.emplace_back(t, s.frames_in.load());
    while (s.rate_points.size() > 2 && t - s.rate_points.front().first > 3.0) s.rate_points.pop_front();
  }
  // UDP into a full queue: the blocks are dropped (the tracker has seen their index
  // range, so they count as udp_overrun, not as a sequence gap) and marked at once as
  // one udp_overrun gap, merged into the queue's last marker while that is one too, so
  // a long overrun is one gap and no drop waits for a later block to be marked.
  std::uint64_t dropped = 0;
  std::vector<daq::stream::TrackedItem> keep;
  for (auto& it : items) {
    if (!it.is_gap && full) {
      dropped += it.block.samples.size() / s.info.axes.size();
      continue;
    }
    if (!it.is_gap) s.live->push(it.block.samples);
    keep.push_back(std::move(it));
  }
  push_items(s, keep);
  if (dropped == 0) return;
  {
    std::lock_guard lock(mutex_);
    if (!s.queue.empty() && s.queue.back().kind == Item::Kind::gap && s.queue.back().reason == "udp_overrun") {
      s.queue.back().lost_samples += static_cast<std::int64_t>(dropped);
    } else {
      Item g;
      g.kind = Item::Kind::gap;
      g.lost_samples = static_cast<std::int64_t>(dropped);
      g.reason = "udp_overrun";
      push(s, std::move(g));
    }
    s.overrun_samples += dropped;  // with the marker: a reader of the count finds it queued
  }
  cv_.notify_one();
  log_.limited(Level::warn, "overrun:" + s.info.id, "stream",
               peer + ": queue of sensor " + s.info.id + " full; UDP message of " + std::to_string(dropped) +
                   " frames dropped and marked as udp_overrun");
}

void Acquisition::poll_streams() {
  const double t = steady_s();
  for (auto& s : sensors_) {
    if (!s->tracker || s->held_since_s == 0 || t - s->held_since_s < config_.udp_reorder_hold_s) continue;
    // Blocks held for a missing predecessor that has not come in time: declare the gap
    // and record them, so a lost datagram never stalls the record of a quiet stream.
    std::vector<daq::stream::TrackedItem> items;
    std::vector<std::string> lines;
    s->tracker->release(items, lines);
    bool full;
    {
      std::lock_guard lock(mutex_);
      full = s->queue_bytes > config_.queue_bytes_per_sensor;
    }
    deliver(*s, items, lines, full, "reorder hold of " + s->info.id);
  }
}

void Acquisition::end_streams() {
  for (auto& s : sensors_) {
    if (!s->tracker || s->tracker->held_blocks() == 0) continue;
    std::vector<daq::stream::TrackedItem> items;
    std::vector<std::string> lines;
    s->tracker->release(items, lines);
    deliver(*s, items, lines, false, "end of streams");  // the recorder drains them before closing
  }
}

void Acquisition::on_malformed(const std::string& peer, const std::string& error) {
  if (error.rfind("connection closed", 0) != 0) malformed_++;
  log_.limited(Level::warn, "malformed:" + peer, "stream", peer + ": " + error);
}

void Acquisition::on_connection(std::uint64_t, const std::string& peer, bool opened) {
  if (opened) {
    connections_total_++;
    connected_++;
  } else {
    connected_--;
  }
  log_.limited(Level::info, "conn", "stream", peer + (opened ? ": connected" : ": disconnected"));
}

json Acquisition::command(const RunCommand& c) {
  std::vector<Sensor*> targets;
  if (c.sensor_id) {
    Sensor* s = find(*c.sensor_id);
    if (!s) throw config::ConfigError("sensor_id = \"" + *c.sensor_id + "\": not a configured sensor");
    targets.push_back(s);
  } else {
    for (auto& s : sensors_) targets.push_back(s.get());
  }
  {
    std::lock_guard lock(mutex_);
    for (Sensor* s : targets) {
      Item it;
      it.kind = Item::Kind::command;
      it.command = c;
      it.command.sensor_id = s->info.id;
      push(*s, std::move(it));
    }
  }
  cv_.notify_one();
  json ids = json::array();
  for (Sensor* s : targets) ids.push_back(s->info.id);
  log_.log(Level::info, "api", std::string("run ") + (c.action == RunCommand::Action::start ? "start '" + c.label + "'" : "stop") +
                                   " queued for " + ids.dump());
  return {{"queued", true}, {"sensors", ids}};
}

void Acquisition::recorder_main() {
  std::unique_ptr<daq::RecordingWriter> writer;
  std::string failure;
  auto fail = [&](std::string what) {
    // HDF5 does not say why a write failed: name a full disk when that is the cause.
    std::error_code ec;
    const auto space = fs::space(config_.recording_folder, ec);
    if (!ec && space.available < (4u << 20))
      what += " (no space left on the device of " + config_.recording_folder.string() + ": " +
              std::to_string(space.available) + " bytes free)";
    failure = what;
    {
      std::lock_guard file_lock(file_mutex_);
      writer.reset();  // closes the file as it is: complete = 0, valid up to the last flush
      writer_open_ = false;
    }
    {
      std::lock_guard lock(mutex_);
      recorder_state_ = "failed: " + what;
    }
    recorder_errors_++;  // after the state: a reader that sees the count sees the state
    log_.log(Level::error, "recorder", what + "; acquisition continues without recording");
  };
  try {
    std::error_code ec;
    fs::create_directories(config_.recording_folder, ec);
    if (!fs::is_directory(config_.recording_folder))
      throw std::runtime_error("recording folder " + config_.recording_folder.string() + " cannot be created" +
                               (ec ? ": " + ec.message() : ""));
    daq::SessionInfo info;
    const std::int64_t now = daq::utc_now_ns();
    std::string stamp = daq::format_utc(now).substr(0, 19);
    std::erase(stamp, '-');
    std::erase(stamp, ':');
    info.session_id = config_.session_prefix + "-" + stamp + "Z";
    info.description = config_.description;
    info.source = "measured";
    info.software_version = config::software_version;
    info.start_utc_ns = now;
    info.rig = config_.rig;
    fs::path file = config_.recording_folder / (info.session_id + ".h5");
    for (int k = 1; fs::exists(file); ++k)
      file = config_.recording_folder / (info.session_id + "-" + std::to_string(k) + ".h5");
    {
      std::lock_guard file_lock(file_mutex_);
      writer = std::make_unique<daq::RecordingWriter>(file, info, daq::WriteMode::live);
      for (const auto& s : sensors_) writer->add_sensor(s->info);
      writer->flush();
      writer_open_ = true;
    }
    std::lock_guard lock(mutex_);
    session_file_ = file.string();
    recorder_state_ = "recording";
    log_.log(Level::info, "recorder", "recording to " + file.string());
  } catch (const std::exception& e) {
    fail(std::string("cannot open the session file: ") + e.what());
  }

  auto last_flush = std::chrono::steady_clock::now();
  const auto interval = std::chrono::duration<double>(config_.flush_interval_s);
  std::vector<std::deque<Item>> work(sensors_.size());
  while (true) {
    bool done;
    {
      std::unique_lock lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(50), [&] {
        if (stopping_) return true;
        for (auto& s : sensors_)
          if (!s->queue.empty()) return true;
        return false;
      });
      for (std::size_t i = 0; i < sensors_.size(); ++i) {
        work[i].swap(sensors_[i]->queue);
        sensors_[i]->queue_bytes = 0;
      }
      done = stopping_;
    }
    for (std::size_t i = 0; i < sensors_.size(); ++i) {
      Sensor& s = *sensors_[i];
      for (Item& it : work[i]) {
        if (!writer) {
          if (it.kind == Item::Kind::block) not_recorded_samples_ += it.block.samples.size() / s.info.axes.size();
          continue;
        }
        try {
          const std::int64_t at = writer->frames(i);
          switch (it.kind) {
            case Item::Kind::block: {
              const std::size_t axes = s.info.axes.size(), n = it.block.samples.size() / axes;
              const double rate = s.info.sample_rate_hz;
              if (!s.have_t0) {
                writer->set_sensor_t0(i, it.block.first_sample_utc_ns);
                s.have_t0 = true;
                s.first_index = it.block.first_sample_index;
                s.first_utc_ns = it.block.first_sample_utc_ns;
                if (config_.schedule_clock == ScheduleClock::first_sample && s.info.id == config_.schedule_sensor) {
                  schedule_origin_utc_ns_ = s.first_utc_ns;
                  schedule_origin_known_ = true;
                }
              }
              auto utc_at = [&](std::size_t k) {
                return it.block.first_sample_utc_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / rate));
              };
              // Sample-clock schedule: split the block at the frames where scheduled runs
              // start or stop, so they begin exactly there.
              std::size_t done = 0;
              while (config_.schedule_clock == ScheduleClock::first_sample && s.sched_next < s.sched.size()) {
                const auto k = schedule_index(s, s.sched[s.sched_next].t_s);
                if (!k) break;  // the reference sensor has sent nothing yet
                const std::int64_t off = std::max<std::int64_t>(*k - static_cast<std::int64_t>(it.block.first_sample_index),
                                                                static_cast<std::int64_t>(done));
                if (off >= static_cast<std::int64_t>(n)) break;
                writer->append(i, std::span<const float>(it.block.samples).subspan(done * axes, (off - done) * axes));
                s.recorded += off - done;
                done = static_cast<std::size_t>(off);
                s.next_utc_ns = utc_at(done);
                apply_scheduled(*writer, s, writer->frames(i));
              }
              writer->append(i, std::span<const float>(it.block.samples).subspan(done * axes));
              s.next_utc_ns = utc_at(n);
              s.recorded += n - done;
              break;
            }
            case Item::Kind::gap:
              writer->add_gap(i, daq::Gap{at, it.lost_samples, it.reason});
              s.gaps_by_reason[reason_index(it.reason)]++;
              break;
            case Item::Kind::command:
              apply_command(*writer, s, it.command, at);
              break;
          }
        } catch (const std::exception& e) {
          fail(std::string("writing failed: ") + e.what());
        }
      }
      work[i].clear();
      // Wall-clock schedule: due runs start (or stop) at the sensor's next frame.
      if (writer && config_.schedule_clock == ScheduleClock::daemon_start) {
        const double now_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
        try {
          while (s.sched_next < s.sched.size() && s.sched[s.sched_next].t_s <= now_s) {
            apply_scheduled(*writer, s, writer->frames(i));
          }
        } catch (const std::exception& e) {
          fail(std::string("writing failed: ") + e.what());
        }
      }
    }
    if (writer && (done || std::chrono::steady_clock::now() - last_flush >= interval ||
                   writer->buffered_frames() > (1 << 22))) {
      try {
        {
          std::lock_guard file_lock(file_mutex_);
          writer->flush();
        }
        last_flush = std::chrono::steady_clock::now();
        std::error_code ec;
        const auto size = fs::file_size(session_file(), ec);
        if (!ec) bytes_written_ = size;
        std::lock_guard lock(mutex_);
        for (auto& r : runs_)
          if (r.open) {
            Sensor* s = find(r.info.sensor_id);
            r.info.sample_count = writer->frames(s->index) - r.info.first_sample;
          }
      } catch (const std::exception& e) {
        fail(std::string("flush failed: ") + e.what());
      }
    }
    if (done) {
      bool empty = true;
      {
        std::lock_guard lock(mutex_);
        for (auto& s : sensors_) empty = empty && s->queue.empty();
      }
      if (!empty) continue;
      break;
    }
  }
  if (writer) {
    try {
      {
        std::lock_guard file_lock(file_mutex_);
        writer_open_ = false;
        writer->commit();
      }
      std::error_code ec;
      const auto size = fs::file_size(session_file(), ec);
      if (!ec) bytes_written_ = size;
      std::lock_guard lock(mutex_);
      for (auto& r : runs_)
        if (r.open) {
          Sensor* s = find(r.info.sensor_id);
          r.info.sample_count = static_cast<std::int64_t>(s->recorded.load()) - r.info.first_sample;
          r.open = false;
        }
      recorder_state_ = "closed";
      log_.log(Level::info, "recorder", "session file closed cleanly: " + session_file_);
    } catch (const std::exception& e) {
      fail(std::string("closing failed: ") + e.what());
    }
  }
}

void Acquisition::apply_command(daq::RecordingWriter& writer, Sensor& s, const RunCommand& c, std::int64_t at,
                                bool scheduled) {
  std::lock_guard lock(mutex_);
  if (s.open_run) {  // a start also ends the sensor's open run
    writer.stop_run(*s.open_run, at);
    runs_[s.open_run_row].info.sample_count = at - runs_[s.open_run_row].info.first_sample;
    runs_[s.open_run_row].open = false;
    s.open_run.reset();
    s.open_run_scheduled = false;
  }
  if (c.action == RunCommand::Action::start) {
    daq::RunInfo r;
    r.label = c.label.empty() ? "run_" + std::to_string(runs_.size()) : c.label;
    r.sensor_id = s.info.id;
    r.speed_rpm = c.speed_rpm;
    r.filling_rate = c.filling_rate;
    r.particle_material = c.particle_material;
    r.particle_diameter_m = c.particle_diameter_m;
    r.first_sample = at;
    r.start_utc_ns = c.start_utc_ns ? *c.start_utc_ns : (s.have_t0 ? s.next_utc_ns : daq::utc_now_ns());
    s.open_run = writer.start_run(r);
    s.open_run_row = runs_.size();
    s.open_run_scheduled = scheduled;
    runs_.push_back({r, true});
  }
}

std::optional<std::int64_t> Acquisition::schedule_index(const Sensor& s, double t_s) const {
  if (!schedule_origin_known_ || !s.have_t0) return std::nullopt;
  // Stream index of the frame at t_s after the reference sensor's first frame; for
  // another sensor via the UTC of its own first frame.
  const double since_first_s = static_cast<double>(schedule_origin_utc_ns_ - s.first_utc_ns) * 1e-9 + t_s;
  return static_cast<std::int64_t>(s.first_index) +
         std::max<std::int64_t>(0, std::llround(since_first_s * s.info.sample_rate_hz));
}

void Acquisition::apply_scheduled(daq::RecordingWriter& writer, Sensor& s, std::int64_t at) {
  const SchedEvent& e = s.sched[s.sched_next++];
  schedule_pending_--;
  const ScheduledRun& run = config_.schedule[e.run];
  if (e.start) {
    apply_command(writer, s, run.command, at, true);
  } else if (s.open_run && s.open_run_scheduled) {  // a stop ends only the scheduled run
    RunCommand stop;
    stop.action = RunCommand::Action::stop;
    apply_command(writer, s, stop, at);
  } else {
    return;
  }
  char t[32];
  std::snprintf(t, sizeof t, "%.6g", e.t_s);
  log_.log(Level::info, "schedule", std::string("run ") + (e.start ? "start '" + run.command.label + "'" : "stop") +
                                        " for " + s.info.id + " at frame " + std::to_string(at) + " (t = " + t + " s)");
}

bool Acquisition::snapshot_live_file(const fs::path& file, const fs::path& copy) const {
  const std::string live = session_file();
  std::error_code ec;
  if (live.empty() || !fs::equivalent(file, live, ec)) return false;
  std::lock_guard file_lock(file_mutex_);
  if (!writer_open_) return false;
  fs::copy_file(live, copy, fs::copy_options::overwrite_existing);
  return true;
}

json Acquisition::status() const {
  json sensors = json::array();
  for (const auto& sp : sensors_) {
    const Sensor& s = *sp;
    daq::stream::IntegrityCounters c;
    double rate = 0;
    {
      std::lock_guard st(s.stats_mutex);
      c = s.counters;
      if (s.rate_points.size() >= 2) {
        const auto& a = s.rate_points.front();
        const auto& b = s.rate_points.back();
        if (b.first > a.first) rate = static_cast<double>(b.second - a.second) / (b.first - a.first);
      }
      if (!s.rate_points.empty() && steady_s() - s.rate_points.back().first > 2.0) rate = 0;
    }
    std::size_t qb;
    {
      std::lock_guard lock(mutex_);
      qb = s.queue_bytes;
    }
    json gaps = json::object();
    for (std::size_t i = 0; i < 6; ++i) gaps[gap_reasons[i]] = s.gaps_by_reason[i].load();
    sensors.push_back({{"id", s.info.id},
                       {"location", s.info.location},
                       {"sample_rate_hz", s.info.sample_rate_hz},
                       {"axes", s.info.axes},
                       {"measured_rate_hz", rate},
                       {"messages", s.messages.load()},
                       {"frames_received", s.frames_in.load()},
                       {"frames_recorded", s.recorded.load()},
                       {"queue_bytes", qb},
                       {"lost_samples", c.lost_samples},
                       {"duplicate_samples", c.duplicate_samples},
                       {"late_dropped_samples", c.late_dropped_samples},
                       {"udp_overrun_samples", s.overrun_samples.load()},
                       {"gaps", gaps}});
  }
  std::lock_guard lock(mutex_);
  json runs = json::array();
  for (std::size_t i = 0; i < runs_.size(); ++i) runs.push_back(run_json(runs_[i].info, runs_[i].open, i));
  return {{"session_file", session_file_},
          {"recorder", recorder_state_},
          {"connected", connected_.load()},
          {"connections_total", connections_total_.load()},
          {"malformed_messages", malformed_.load()},
          {"unknown_sensor_messages", unknown_sensor_.load()},
          {"rejected_messages", rejected_.load()},
          {"control_errors", control_errors_.load()},
          {"api_errors", api_errors_.load()},
          {"recorder_errors", recorder_errors_.load()},
          {"bytes_written", bytes_written_.load()},
          {"schedule", {{"relative_to", config_.schedule_clock == ScheduleClock::none           ? "none"
                                        : config_.schedule_clock == ScheduleClock::first_sample ? "first_sample"
                                                                                                 : "daemon_start"},
                        {"sensor", config_.schedule_sensor},
                        {"runs", config_.schedule.size()},
                        {"pending_events", schedule_pending_.load()}}},
          {"sensors", sensors},
          {"runs", runs}};
}

std::string Acquisition::metrics() const {
  std::string m;
  auto line = [&](const std::string& name, const std::string& labels, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    m += name + (labels.empty() ? "" : "{" + labels + "}") + " " + buf + "\n";
  };
  auto help = [&](const std::string& name, const char* type, const char* text) {
    m += "# HELP " + name + " " + text + "\n# TYPE " + name + " " + type + "\n";
  };
  help("pdrig_samples_total", "counter", "Frames (samples per axis) received per sensor.");
  for (const auto& s : sensors_) line("pdrig_samples_total", "sensor=\"" + s->info.id + "\"", double(s->frames_in.load()));
  help("pdrig_samples_recorded_total", "counter", "Frames handed to the session file per sensor.");
  for (const auto& s : sensors_) line("pdrig_samples_recorded_total", "sensor=\"" + s->info.id + "\"", double(s->recorded.load()));
  help("pdrig_frames_total", "counter", "Stream messages accepted per sensor.");
  for (const auto& s : sensors_) line("pdrig_frames_total", "sensor=\"" + s->info.id + "\"", double(s->messages.load()));
  help("pdrig_frames_rejected_total", "counter", "Messages rejected, by reason.");
  line("pdrig_frames_rejected_total", "reason=\"malformed\"", double(malformed_.load()));
  line("pdrig_frames_rejected_total", "reason=\"unknown_sensor\"", double(unknown_sensor_.load()));
  line("pdrig_frames_rejected_total", "reason=\"axes\"", double(rejected_.load()));
  line("pdrig_frames_rejected_total", "reason=\"control\"", double(control_errors_.load()));
  help("pdrig_gaps_total", "counter", "Gap markers recorded, by sensor and reason.");
  for (const auto& s : sensors_)
    for (std::size_t i = 0; i < 6; ++i)
      line("pdrig_gaps_total", "sensor=\"" + s->info.id + "\",reason=\"" + gap_reasons[i] + "\"",
           double(s->gaps_by_reason[i].load()));
  help("pdrig_lost_samples_total", "counter", "Frames missing from the record (sequence gaps and UDP overruns).");
  for (const auto& s : sensors_) {
    std::lock_guard st(s->stats_mutex);
    line("pdrig_lost_samples_total", "sensor=\"" + s->info.id + "\"",
         double(s->counters.lost_samples + s->overrun_samples.load()));
  }
  help("pdrig_bytes_written", "gauge", "Size of the session file after the last flush.");
  line("pdrig_bytes_written", "", double(bytes_written_.load()));
  help("pdrig_queue_depth_bytes", "gauge", "Bytes waiting for the recorder, per sensor.");
  {
    std::lock_guard lock(mutex_);
    for (const auto& s : sensors_) line("pdrig_queue_depth_bytes", "sensor=\"" + s->info.id + "\"", double(s->queue_bytes));
  }
  help("pdrig_connected_sensors", "gauge", "Open stream connections.");
  line("pdrig_connected_sensors", "", double(connected_.load()));
  help("pdrig_connections_total", "counter", "Stream connections accepted.");
  line("pdrig_connections_total", "", double(connections_total_.load()));
  help("pdrig_api_errors_total", "counter", "Rejected HTTP API requests.");
  line("pdrig_api_errors_total", "", double(api_errors_.load()));
  help("pdrig_recorder_errors_total", "counter", "Recorder failures (file not writable, disk full).");
  line("pdrig_recorder_errors_total", "", double(recorder_errors_.load()));
  help("pdrig_samples_not_recorded_total", "counter", "Frames received while the recorder had failed.");
  line("pdrig_samples_not_recorded_total", "", double(not_recorded_samples_.load()));
  return m;
}

json Acquisition::live(const std::string& id, std::size_t trace_frames, std::size_t max_bins) const {
  Sensor* s = find(id);
  if (!s) throw config::ConfigError("sensor = \"" + id + "\": not a configured sensor");
  auto snap = s->live->snapshot(trace_frames);
  json psd = json::array(), freq = json::array();
  const std::size_t nb = snap.psd_frequency_hz.size();
  const std::size_t step = nb > max_bins ? (nb + max_bins - 1) / max_bins : 1;
  for (std::size_t b = 0; b < nb; b += step) freq.push_back(snap.psd_frequency_hz[b]);
  for (const auto& axis : snap.psd) {
    json a = json::array();
    for (std::size_t b = 0; b < axis.size(); b += step) {  // max over the merged bins keeps peaks visible
      double v = 0;
      for (std::size_t k = b; k < std::min(b + step, axis.size()); ++k) v = std::max(v, axis[k]);
      a.push_back(v);
    }
    psd.push_back(a);
  }
  return {{"sensor", id},
          {"axes", s->info.axes},
          {"sample_rate_hz", s->info.sample_rate_hz},
          {"frames_total", snap.frames_total},
          {"rms", snap.rms},
          {"vector_rms", snap.vector_rms},
          {"trace", snap.trace},
          {"psd_frequency_hz", freq},
          {"psd", psd},
          {"psd_unit", "(m/s^2)^2/Hz"}};
}

}  // namespace pdrig::app::server
