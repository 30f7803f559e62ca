#include "app/server/sim_twin.hpp"

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "app/sim_session.hpp"
#include "daq/json_number.hpp"
#include "daq/session_input.hpp"
#include "daq/study_table.hpp"

namespace pdrig::app::server {

namespace fs = std::filesystem;
using daq::json_number;
using nlohmann::json;

namespace {

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const char* state_name(int s) {
  static const char* names[] = {"queued", "running", "done", "failed"};
  return names[s];
}

std::string number_text(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

/// Throws ConfigError naming simulation.cache_folder when the folder cannot be made or written.
void check_writable(const fs::path& dir) {
  const std::string key = "simulation.cache_folder = \"" + dir.string() + "\": ";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw config::ConfigError(key + "cannot be created" + (ec ? " (" + ec.message() + ")" : ""));
  const fs::path probe = dir / (".pdrig-write-test-" + std::to_string(::getpid()));
  {
    std::ofstream out(probe);
    out << "probe\n";
    if (!out.flush()) throw config::ConfigError(key + "not writable (simulated points are stored there)");
  }
  fs::remove(probe, ec);
}

json table_json(const std::vector<daq::StudyPoint>& pts) {
  if (pts.empty()) return nullptr;
  const daq::StudyTable t = daq::make_study_table(pts, "vector_rms", "m/s^2");
  json cells = json::array(), best = json::array();
  for (const auto& row : t.cells) {
    json r = json::array();
    for (const auto& c : row) r.push_back(c ? json_number(*c) : json(nullptr));
    cells.push_back(r);
  }
  for (const auto& b : t.best)
    best.push_back({{"speed_rpm", json_number(b.speed_rpm)},
                    {"filling_rate", json_number(b.filling_rate)},
                    {"value", json_number(b.value)},
                    {"baseline", b.baseline ? json_number(*b.baseline) : json(nullptr)},
                    {"reduction_db", b.reduction_db ? json_number(*b.reduction_db) : json(nullptr)},
                    {"reduction_percent", b.reduction_percent ? json_number(*b.reduction_percent) : json(nullptr)}});
  json speeds = json::array(), fills = json::array();
  for (double s : t.speeds_rpm) speeds.push_back(json_number(s));
  for (double f : t.filling_rates) fills.push_back(json_number(f));
  return {{"speeds_rpm", speeds}, {"filling_rates", fills}, {"cells", cells}, {"best", best}};
}

}  // namespace

SimTwin::SimTwin(const DaemonConfig& cfg, const Acquisition& acq, Logger& log, fs::path pdrig_exe)
    : cfg_(cfg), sc_(*cfg.simulation), acq_(acq), log_(log), exe_(std::move(pdrig_exe)), store_("", "") {
  try {
    case_ = sim::load_sim_case(sc_.case_file, sc_.set);
  } catch (const std::exception& e) {
    throw config::ConfigError("simulation.case = \"" + sc_.case_file.string() + "\": " + e.what());
  }
  check_writable(sc_.cache_folder);
  store_ = PointStore(sc_.cache_folder, case_digest(case_.text));
  compare_.mesh_harmonics = cfg_.analysis.mesh_harmonics;
}

SimTwin::~SimTwin() { stop(); }

void SimTwin::start() {
  {
    std::lock_guard lock(mutex_);
    for (const auto& run : cfg_.schedule) {
      const auto& c = run.command;
      if (!std::isfinite(c.speed_rpm) || !std::isfinite(c.filling_rate)) continue;
      enqueue(find_or_add(c.speed_rpm, c.filling_rate, "schedule"), false);
    }
  }
  log_.log(Level::info, "sim", "live twin: case " + sc_.case_file.string() + " (digest " + store_.digest() +
                                   "), point store " + sc_.cache_folder.string() + ", " + std::to_string(sc_.jobs) +
                                   " point(s) at once, nice " + std::to_string(sc_.nice));
  supervisor_ = std::thread([this] { supervise(); });
  analyst_ = std::thread([this] { analyse(); });
}

void SimTwin::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (supervisor_.joinable()) supervisor_.join();
  if (analyst_.joinable()) analyst_.join();
}

std::size_t SimTwin::find_or_add(double rpm_in, double phi_in, const std::string& origin) {
  const auto [rpm, phi] = store_point_of(rpm_in, phi_in);
  for (std::size_t i = 0; i < points_.size(); ++i)
    if (points_[i].speed_rpm == rpm && points_[i].filling_rate == phi) return i;
  Point p;
  p.speed_rpm = rpm;
  p.filling_rate = phi;
  p.origin = origin;
  try {
    sim::check_points(case_, {rpm}, {phi}, "point " + point_label(rpm, phi));
    if (store_.has(rpm, phi)) {
      p.state = State::done;
      p.origin = "store";
      p.progress = 1;
    }
  } catch (const std::exception& e) {
    p.state = State::failed;
    p.error = e.what();
  }
  points_.push_back(std::move(p));
  version_++;
  return points_.size() - 1;
}

void SimTwin::enqueue(std::size_t i, bool front) {
  Point& p = points_[i];
  if (p.state == State::done || p.state == State::running) return;
  if (p.state == State::failed) {
    // Retry on request; a point the case cannot simulate fails again at once.
    try {
      sim::check_points(case_, {p.speed_rpm}, {p.filling_rate}, "point " + point_label(p.speed_rpm, p.filling_rate));
    } catch (const std::exception& e) {
      set_state(p, State::failed, e.what());
      return;
    }
    set_state(p, State::queued);
  }
  queue_.erase(std::remove(queue_.begin(), queue_.end(), i), queue_.end());
  if (front) queue_.push_front(i);
  else queue_.push_back(i);
  version_++;
  cv_.notify_all();
}

void SimTwin::set_state(Point& p, State s, const std::string& error) {
  p.state = s;
  p.error = error;
  if (s == State::queued) p.progress = 0;
  version_++;
}

void SimTwin::supervise() {
  double last_watch = 0;
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      if (stopping_) break;
      launch_due();
    }
    poll_children();
    if (steady_s() - last_watch >= 0.2) {
      last_watch = steady_s();
      watch_runs();
    }
  }
  // Stop: the children go (SIGTERM, then SIGKILL after 1 s); finished points stay stored.
  std::lock_guard lock(mutex_);
  for (auto& p : points_)
    if (p.proc) p.proc->signal_group(SIGTERM);
  for (int k = 0; k < 20; ++k) {
    bool any = false;
    for (auto& p : points_)
      if (p.proc && !p.proc->poll_exit()) any = true;
    if (!any) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& p : points_)
    if (p.proc) {
      p.proc.reset();
      set_state(p, State::failed, "stopped with the daemon (not finished)");
    }
}

void SimTwin::launch_due() {
  int running = 0;
  for (const auto& p : points_) running += p.state == State::running;
  while (running < sc_.jobs && !queue_.empty()) {
    const std::size_t i = queue_.front();
    queue_.pop_front();
    Point& p = points_[i];
    std::vector<std::string> argv = {exe_.string(), "sim-point", "--config", sc_.case_file.string()};
    for (const auto& s : sc_.set) argv.insert(argv.end(), {"--set", s});
    argv.insert(argv.end(), {"--speed-rpm", number_text(p.speed_rpm), "--fill", number_text(p.filling_rate),
                             "--points-dir", sc_.cache_folder.string(), "--threads", std::to_string(sc_.threads_per_job)});
    try {
      p.proc = std::make_unique<PointProcess>(argv, sc_.launcher, sc_.threads_per_job, sc_.nice);
      p.started_s = steady_s();
      p.timed_out = false;
      set_state(p, State::running);
      ++running;
      log_.log(Level::info, "sim", "point " + point_label(p.speed_rpm, p.filling_rate) + " started (pid " +
                                       std::to_string(p.proc->pid()) + ")");
    } catch (const std::exception& e) {
      set_state(p, State::failed, std::string("cannot start the simulator: ") + e.what());
    }
  }
}

void SimTwin::poll_children() {
  std::vector<pollfd> fds;
  {
    std::lock_guard lock(mutex_);
    for (const auto& p : points_)
      if (p.proc) fds.push_back({p.proc->fd(), POLLIN, 0});
  }
  if (fds.empty()) {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, std::chrono::milliseconds(100), [&] { return stopping_ || !queue_.empty(); });
    return;
  }
  ::poll(fds.data(), fds.size(), 100);
  std::lock_guard lock(mutex_);
  const double now = steady_s();
  for (auto& p : points_) {
    if (!p.proc) continue;
    p.proc->read_available([&](const std::string& line) {
      double t = 0, total = 0;
      if (std::sscanf(line.c_str(), "progress %lf %lf", &t, &total) == 2 && total > 0) {
        p.progress = std::clamp(t / total, 0.0, 1.0);
        version_++;
      }
    });
    if (!p.timed_out && now - p.started_s > sc_.timeout_s) {
      p.timed_out = true;
      p.proc->signal_group(SIGKILL);
    }
    const auto exit = p.proc->poll_exit();
    if (!exit) continue;
    p.proc.reset();
    p.finished_s = now;
    const std::string label = point_label(p.speed_rpm, p.filling_rate);
    std::string error = p.timed_out ? "timed out after " + number_text(sc_.timeout_s) + " s (simulation.timeout_s)" : *exit;
    if (error.empty()) {
      try {
        if (!store_.has(p.speed_rpm, p.filling_rate)) error = "the simulator exited without storing the point";
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
    if (error.empty()) {
      p.progress = 1;
      finished_wall_s_.push_back(now - p.started_s);
      set_state(p, State::done);
      log_.log(Level::info, "sim", "point " + label + " done in " + number_text(std::round(now - p.started_s)) + " s");
    } else {
      set_state(p, State::failed, error);
      log_.log(Level::warn, "sim", "point " + label + " failed: " + error + "; acquisition continues");
    }
    analyst_work_ = true;
    cv_.notify_all();  // the analyst picks up a done point at once
  }
}

void SimTwin::watch_runs() {
  json runs;
  try {
    runs = acq_.status().at("runs");
  } catch (const std::exception& e) {
    log_.limited(Level::error, "sim-watch", "sim", std::string("reading the runs: ") + e.what());
    return;
  }
  std::lock_guard lock(mutex_);
  const double now = steady_s();
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const json& r = runs[k];
    if (k >= runs_.size()) {
      Run run;
      if (r["speed_rpm"].is_null() || r["filling_rate"].is_null()) {
        run.note = "no simulation: the run's speed_rpm or filling_rate is unknown (null)";
      } else {
        run.point = find_or_add(r["speed_rpm"].get<double>(), r["filling_rate"].get<double>(), "run");
        enqueue(*run.point, r["open"].get<bool>());  // the current run's point first
      }
      runs_.push_back(std::move(run));
    }
    Run& run = runs_[k];
    run.info = r;
    if (!r["open"].get<bool>() && run.closed_seen_s == 0) run.closed_seen_s = now;
  }
}

void SimTwin::analyse() {
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(250), [&] { return stopping_ || analyst_work_; });
      if (stopping_) return;
      analyst_work_ = false;
    }
    try {
      analyse_points_once();
      analyse_runs_once();
    } catch (const std::exception& e) {  // never let the analyst die
      log_.limited(Level::error, "sim-analyse", "sim", std::string("analysis: ") + e.what());
    }
  }
}

void SimTwin::analyse_points_once() {
  std::vector<std::size_t> todo;
  {
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < points_.size(); ++i)
      if (points_[i].state == State::done && !points_[i].figures) todo.push_back(i);
  }
  for (std::size_t i : todo) {
    double rpm, phi;
    {
      std::lock_guard lock(mutex_);
      rpm = points_[i].speed_rpm;
      phi = points_[i].filling_rate;
    }
    std::shared_ptr<const PointFigures> f;
    std::string error;
    try {
      std::lock_guard h5(hdf5_mutex());
      f = std::make_shared<const PointFigures>(analyse_point(store_.file(rpm, phi), cfg_.analysis, cfg_.live_nperseg));
    } catch (const std::exception& e) {
      error = std::string("cannot analyse the stored point: ") + e.what();
    }
    std::lock_guard lock(mutex_);
    if (f) {
      points_[i].figures = f;
      version_++;
    } else {
      set_state(points_[i], State::failed, error);
    }
  }
}

void SimTwin::analyse_runs_once() {
  // Closed runs with a point, not analysed yet, closed for two flush intervals (so the
  // file holds all their samples): one copy of the live file serves them all.
  std::vector<std::size_t> todo;
  {
    std::lock_guard lock(mutex_);
    const double now = steady_s();
    for (std::size_t k = 0; k < runs_.size(); ++k) {
      const Run& r = runs_[k];
      if (r.point && r.closed_seen_s > 0 && !r.measured && r.measured_error.empty() &&
          now - r.closed_seen_s > 2 * cfg_.flush_interval_s + 0.1)
        todo.push_back(k);
    }
  }
  if (!todo.empty()) {
    const fs::path live = acq_.session_file();
    const fs::path copy = fs::temp_directory_path() / ("pdrig-twin-" + std::to_string(::getpid()) + ".h5");
    fs::path source = live;
    struct Remove {
      fs::path p;
      ~Remove() {
        std::error_code ec;
        fs::remove(p, ec);
      }
    } remove_copy{copy};
    std::optional<daq::SessionInput> input;
    std::string error;
    try {
      if (acq_.snapshot_live_file(live, copy)) source = copy;
      std::lock_guard h5(hdf5_mutex());
      input = daq::open_session_input(source, daq::ImportOptions{}, daq::RunDefaults{});
    } catch (const std::exception& e) {
      error = e.what();
    }
    for (std::size_t k : todo) {
      json info;
      {
        std::lock_guard lock(mutex_);
        info = runs_[k].info;
      }
      std::optional<daq::RunResult> result;
      std::string why = error;
      if (input) {
        for (std::size_t j = 0; j < input->info.runs.size() && !result && why.empty(); ++j) {
          const auto& ri = input->info.runs[j];
          if (ri.label != info["label"] || ri.sensor_id != info["sensor_id"] || ri.first_sample != info["first_sample"])
            continue;
          try {
            std::lock_guard h5(hdf5_mutex());
            result = daq::analyze_run(*input, j, cfg_.analysis);
          } catch (const std::exception& e) {
            why = e.what();
          }
        }
        if (!result && why.empty()) continue;  // not in the file yet: next round
      }
      std::lock_guard lock(mutex_);
      if (result) runs_[k].measured = std::move(result);
      else runs_[k].measured_error = "cannot analyse the run: " + why;
      version_++;
    }
  }
  // Comparisons of analysed runs whose point is done and analysed.
  std::lock_guard lock(mutex_);
  for (auto& r : runs_) {
    if (!r.measured || !r.comparison.is_null() || !r.point) continue;
    const auto& f = points_[*r.point].figures;
    if (!f) continue;
    try {
      r.comparison = comparison_json(*r.measured, f->report, compare_);
    } catch (const std::exception& e) {
      r.comparison = {{"error", e.what()}};
    }
    version_++;
  }
}

json SimTwin::point_state_json(const Point& p, double now_s) const {
  json eta = nullptr;
  if (p.state == State::running && p.progress > 0.01) {
    eta = (now_s - p.started_s) * (1 - p.progress) / p.progress;
  } else if (p.state == State::queued && !finished_wall_s_.empty()) {
    double mean = 0;
    for (double w : finished_wall_s_) mean += w;
    mean /= static_cast<double>(finished_wall_s_.size());
    const auto self = static_cast<std::size_t>(&p - points_.data());
    const auto pos = static_cast<std::size_t>(std::find(queue_.begin(), queue_.end(), self) - queue_.begin());
    eta = mean * (static_cast<double>(pos / static_cast<std::size_t>(sc_.jobs)) + 1);
  } else if (p.state == State::done) {
    eta = 0.0;
  }
  return {{"speed_rpm", p.speed_rpm},
          {"filling_rate", p.filling_rate},
          {"label", point_label(p.speed_rpm, p.filling_rate)},
          {"state", state_name(static_cast<int>(p.state))},
          {"progress", p.progress},
          {"eta_s", eta},
          {"error", p.error.empty() ? json(nullptr) : json(p.error)},
          {"origin", p.origin},
          {"elapsed_s", p.state == State::running ? json(now_s - p.started_s) : json(nullptr)},
          {"pid", p.proc ? json(p.proc->pid()) : json(nullptr)},
          {"analysed", p.figures != nullptr}};
}

json SimTwin::study_json() const {
  std::vector<daq::StudyPoint> measured, simulated;
  for (const auto& r : runs_)
    if (r.measured) measured.push_back({r.measured->run.speed_rpm, r.measured->run.filling_rate, r.measured->vector_rms});
  for (const auto& p : points_)
    if (p.figures) simulated.push_back({p.speed_rpm, p.filling_rate, p.figures->report.vector_rms});
  return {{"metric", "vector_rms"}, {"unit", "m/s^2"}, {"measured", table_json(measured)}, {"simulated", table_json(simulated)}};
}

json SimTwin::state() const {
  std::lock_guard lock(mutex_);
  const double now = steady_s();
  json pts = json::array();
  // Queue order first (running, then queued in order), then done and failed.
  for (const auto& p : points_)
    if (p.state == State::running) pts.push_back(point_state_json(p, now));
  for (std::size_t i : queue_) pts.push_back(point_state_json(points_[i], now));
  for (const auto& p : points_)
    if (p.state == State::done || p.state == State::failed) pts.push_back(point_state_json(p, now));
  return {{"case", sc_.case_file.string()},
          {"case_name", case_.name},
          {"digest", store_.digest()},
          {"cache_folder", sc_.cache_folder.string()},
          {"jobs", sc_.jobs},
          {"threads_per_job", sc_.threads_per_job},
          {"nice", sc_.nice},
          {"launcher", sc_.launcher},
          {"timeout_s", sc_.timeout_s},
          {"version", version_.load()},
          {"points", pts},
          {"study", study_json()}};
}

std::optional<json> SimTwin::point(double speed_rpm, double filling_rate, std::string* why) const {
  const auto [rpm, phi] = store_point_of(speed_rpm, filling_rate);
  std::shared_ptr<const PointFigures> f;
  {
    std::lock_guard lock(mutex_);
    for (const auto& p : points_)
      if (p.speed_rpm == rpm && p.filling_rate == phi) {
        if (p.figures && p.state == State::done) f = p.figures;
        else if (why) *why = std::string("point ") + point_label(rpm, phi) + " is " + state_name(static_cast<int>(p.state)) +
                             (p.state == State::done ? " (being analysed)" : "") + (p.error.empty() ? "" : ": " + p.error);
      }
  }
  if (!f) {
    if (why && why->empty()) *why = "point " + point_label(rpm, phi) + " is not known (queue it with POST /api/sim/points)";
    return std::nullopt;
  }
  return point_json(*f);
}

json SimTwin::queue_request(const std::string& body) {
  json j;
  try {
    j = json::parse(body);
  } catch (const std::exception& e) {
    throw config::ConfigError(std::string("POST /api/sim/points: body is not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("points") || !j["points"].is_array() || j["points"].empty())
    throw config::ConfigError("POST /api/sim/points: expected {\"points\": [{\"speed_rpm\": 300, \"filling_rate\": 0.88}, ...]}");
  std::vector<std::pair<double, double>> pts;
  for (std::size_t k = 0; k < j["points"].size(); ++k) {
    const json& p = j["points"][k];
    const std::string where = "POST /api/sim/points: points[" + std::to_string(k) + "]";
    if (!p.is_object() || !p.contains("speed_rpm") || !p["speed_rpm"].is_number() || !p.contains("filling_rate") ||
        !p["filling_rate"].is_number())
      throw config::ConfigError(where + ": expected {\"speed_rpm\": number [rpm], \"filling_rate\": number [0..1]}");
    const double rpm = p["speed_rpm"].get<double>(), phi = p["filling_rate"].get<double>();
    if (!(rpm > 0) || !std::isfinite(rpm)) throw config::ConfigError(where + ".speed_rpm = " + p["speed_rpm"].dump() + ": must be > 0");
    if (!(phi >= 0 && phi <= 1)) throw config::ConfigError(where + ".filling_rate = " + p["filling_rate"].dump() + ": must be in [0, 1]");
    pts.emplace_back(rpm, phi);
  }
  std::lock_guard lock(mutex_);
  json out = json::array();
  const double now = steady_s();
  for (const auto& [rpm, phi] : pts) {
    const std::size_t i = find_or_add(rpm, phi, "api");
    enqueue(i, false);
    out.push_back(point_state_json(points_[i], now));
  }
  return {{"queued", out}};
}

std::string SimTwin::point_note(std::size_t i) const {
  const Point& p = points_[i];
  std::string s = state_name(static_cast<int>(p.state));
  if (!p.error.empty()) s += ": " + p.error;
  return s;
}

void SimTwin::decorate_live(json& live) const {
  const std::string sensor = live.at("sensor").get<std::string>();
  std::shared_ptr<const PointFigures> f;
  json simulation = "no run open for this sensor";
  std::string run_label;
  {
    std::lock_guard lock(mutex_);
    for (auto it = runs_.rbegin(); it != runs_.rend(); ++it) {
      if (it->info.is_null() || it->info["sensor_id"] != sensor || !it->info["open"].get<bool>()) continue;
      run_label = it->info["label"].get<std::string>();
      if (!it->point) {
        simulation = it->note;
      } else {
        simulation = point_note(*it->point);
        if (points_[*it->point].state == State::done) f = points_[*it->point].figures;
        if (points_[*it->point].state == State::done && !f) simulation = "done (being analysed)";
      }
      break;
    }
  }
  live["simulation"] = simulation;
  if (!f) {
    live["simulated"] = nullptr;
    return;
  }
  json o = overlay_json(*f, live, cfg_.live_nperseg);
  o["run_label"] = run_label;
  live["simulated"] = std::move(o);
}

void SimTwin::decorate_status(json& status) const {
  std::lock_guard lock(mutex_);
  int counts[4] = {0, 0, 0, 0};
  for (const auto& p : points_) counts[static_cast<int>(p.state)]++;
  status["simulation"] = {{"case", sc_.case_file.string()}, {"digest", store_.digest()}, {"queued", counts[0]},
                          {"running", counts[1]}, {"done", counts[2]}, {"failed", counts[3]}, {"version", version_.load()}};
  auto& runs = status["runs"];
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (k >= runs_.size()) {
      runs[k]["simulation"] = "not seen by the twin yet";
      runs[k]["comparison"] = nullptr;
      continue;
    }
    const Run& r = runs_[k];
    std::string note = r.point ? point_note(*r.point) : r.note;
    if (!r.measured_error.empty()) note += "; " + r.measured_error;
    runs[k]["simulation"] = note;
    runs[k]["comparison"] = r.comparison;
  }
}

bool SimTwin::merged_points_for(const fs::path& session, const fs::path& out) const {
  std::vector<sim::PointResult> pts;
  std::lock_guard h5(hdf5_mutex());
  const daq::SessionInput input = daq::open_session_input(session, daq::ImportOptions{}, daq::RunDefaults{});
  for (const auto& [rpm, phi] : session_points(input.info, nullptr)) {
    const fs::path f = store_.file(rpm, phi);
    if (!fs::exists(f)) continue;
    std::string digest;
    auto got = read_sim_session(f, &digest);
    if (digest != store_.digest() || got.size() != 1) continue;  // another case's point: not this twin's
    pts.push_back(std::move(got[0]));
  }
  if (pts.empty()) return false;
  write_sim_session(out, case_, pts, "pdrig serve (live twin)");
  return true;
}

}  // namespace pdrig::app::server
