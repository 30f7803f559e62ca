#include "app/point_store.hpp"

#include <algorithm>
#include <cmath>

#include "app/sim_session.hpp"
#include "config/params.hpp"

namespace pdrig::app {

std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

std::filesystem::path PointStore::file(double speed_rpm, double filling_rate) const {
  return dir_ / (point_label(speed_rpm, filling_rate) + ".h5");
}

bool PointStore::has(double speed_rpm, double filling_rate) const {
  const auto f = file(speed_rpm, filling_rate);
  std::lock_guard lock(hdf5_mutex());
  if (!std::filesystem::exists(f)) return false;
  std::string digest;
  auto got = read_sim_session(f, &digest);
  if (digest != digest_)
    throw config::ConfigError(f.string() + ": simulated from a different case (digest " + digest + ", this case " +
                              digest_ + "); remove " + dir_.string() + " to start over, or use another point folder");
  if (got.size() != 1 || std::abs(got[0].speed_rpm - speed_rpm) > 1e-9 ||
      std::abs(got[0].filling_rate - filling_rate) > 1e-12)
    throw config::ConfigError(f.string() + ": does not hold the single point " + point_label(speed_rpm, filling_rate));
  return true;
}

void PointStore::store(const sim::SimCase& c, const sim::PointResult& r, const std::string& producer) const {
  std::lock_guard lock(hdf5_mutex());
  write_sim_session(file(r.speed_rpm, r.filling_rate), c, {r}, producer);
}

sim::PointResult PointStore::load(double speed_rpm, double filling_rate) const {
  std::lock_guard lock(hdf5_mutex());
  auto got = read_sim_session(file(speed_rpm, filling_rate));
  return std::move(got.at(0));
}

std::pair<double, double> store_point_of(double speed_rpm, double filling_rate) {
  return {std::round(speed_rpm), std::round(filling_rate * 1e4) / 1e4};
}

std::vector<std::pair<double, double>> session_points(const daq::SessionInfo& s, std::vector<std::string>* unknown) {
  std::vector<std::pair<double, double>> out;
  for (const auto& r : s.runs) {
    if (!std::isfinite(r.speed_rpm) || !std::isfinite(r.filling_rate)) {
      if (unknown) unknown->push_back(r.label);
      continue;
    }
    out.push_back(store_point_of(r.speed_rpm, r.filling_rate));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace pdrig::app
