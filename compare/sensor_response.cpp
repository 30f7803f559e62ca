#include "compare/sensor_response.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "config/params.hpp"

namespace pdrig::compare {

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

}  // namespace

double SensorResponse::power_gain(const std::string& axis, double f_hz) const {
  const std::vector<double>& g = gain.at(axis);
  const auto& f = frequency_hz;
  double h;
  if (f_hz <= f.front()) h = g.front();
  else if (f_hz >= f.back()) h = g.back();
  else {
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(f.begin(), f.end(), f_hz) - f.begin());
    const double t = (f_hz - f[k - 1]) / (f[k] - f[k - 1]);
    h = g[k - 1] + t * (g[k] - g[k - 1]);
  }
  return h * h;
}

SensorResponse load_sensor_response(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw config::ConfigError(file.string() + ": cannot open the sensor response");
  SensorResponse r;
  r.source = file.string();
  std::vector<std::string> axes;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string where = file.string() + ":" + std::to_string(n) + ": ";
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const auto cells = split_csv(line);
    if (axes.empty()) {
      if (cells.size() < 2 || cells[0] != "frequency_hz")
        throw config::ConfigError(where + "expected the header frequency_hz,AXIS,... (e.g. frequency_hz,x,y,z)");
      for (std::size_t i = 1; i < cells.size(); ++i) {
        if (cells[i].empty() || r.gain.count(cells[i]))
          throw config::ConfigError(where + "axis column " + std::to_string(i + 1) + " is empty or repeated");
        axes.push_back(cells[i]);
        r.gain[cells[i]];
      }
      continue;
    }
    if (cells.size() != axes.size() + 1)
      throw config::ConfigError(where + std::to_string(cells.size()) + " values, expected " +
                                std::to_string(axes.size() + 1) + " (frequency_hz and one gain per axis)");
    std::vector<double> v;
    for (const auto& c : cells) {
      std::size_t used = 0;
      double x = 0;
      try {
        x = std::stod(c, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != c.size() || !std::isfinite(x))
        throw config::ConfigError(where + "'" + c + "' is not a finite number");
      v.push_back(x);
    }
    if (!r.frequency_hz.empty() && !(v[0] > r.frequency_hz.back()))
      throw config::ConfigError(where + "frequency " + cells[0] + " Hz does not increase");
    r.frequency_hz.push_back(v[0]);
    for (std::size_t i = 0; i < axes.size(); ++i) {
      if (v[i + 1] < 0) throw config::ConfigError(where + "gain " + cells[i + 1] + " of axis " + axes[i] + " is negative");
      r.gain[axes[i]].push_back(v[i + 1]);
    }
  }
  if (axes.empty() || r.frequency_hz.empty())
    throw config::ConfigError(file.string() + ": no sensor response rows (expected a header frequency_hz,AXIS,... "
                                              "and at least one row)");
  return r;
}

}  // namespace pdrig::compare
