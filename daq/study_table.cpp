#include "daq/study_table.hpp"

#include <algorithm>
#include <cmath>

namespace pdrig::daq {

namespace {

bool same(double a, double b, double tol) {
  return (std::isnan(a) && std::isnan(b)) || std::abs(a - b) <= tol;
}

/// Distinct values, ascending, NaN last.
std::vector<double> distinct(std::vector<double> v, double tol) {
  std::sort(v.begin(), v.end(), [](double a, double b) {
    if (std::isnan(a)) return false;
    if (std::isnan(b)) return true;
    return a < b;
  });
  std::vector<double> out;
  for (double x : v)
    if (out.empty() || !same(out.back(), x, tol)) out.push_back(x);
  return out;
}

std::size_t index_of(const std::vector<double>& axis, double v, double tol) {
  for (std::size_t i = 0; i < axis.size(); ++i)
    if (same(axis[i], v, tol)) return i;
  return axis.size();
}

}  // namespace

StudyTable make_study_table(const std::vector<StudyPoint>& points, std::string metric,
                            std::string unit) {
  StudyTable t;
  t.metric = std::move(metric);
  t.unit = std::move(unit);
  std::vector<double> speeds, fills;
  for (const auto& p : points) {
    speeds.push_back(p.speed_rpm);
    fills.push_back(p.filling_rate);
  }
  t.speeds_rpm = distinct(speeds, same_speed_tolerance_rpm);
  t.filling_rates = distinct(fills, same_fill_tolerance);
  const std::size_t rows = t.filling_rates.size(), cols = t.speeds_rpm.size();
  std::vector<std::vector<double>> sum_sq(rows, std::vector<double>(cols, 0.0));
  t.runs.assign(rows, std::vector<int>(cols, 0));
  for (const auto& p : points) {
    std::size_t r = index_of(t.filling_rates, p.filling_rate, same_fill_tolerance);
    std::size_t c = index_of(t.speeds_rpm, p.speed_rpm, same_speed_tolerance_rpm);
    sum_sq[r][c] += p.value * p.value;
    ++t.runs[r][c];
  }
  t.cells.assign(rows, std::vector<std::optional<double>>(cols));
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t c = 0; c < cols; ++c)
      if (t.runs[r][c] > 0) t.cells[r][c] = std::sqrt(sum_sq[r][c] / t.runs[r][c]);

  for (std::size_t c = 0; c < cols; ++c) {
    StudyBest b{t.speeds_rpm[c], NAN, NAN, std::nullopt, std::nullopt, std::nullopt};
    for (std::size_t r = 0; r < rows; ++r) {
      const double phi = t.filling_rates[r];
      if (!t.cells[r][c]) continue;
      if (phi == 0.0) {
        b.baseline = *t.cells[r][c];
      } else if (phi > 0 && (std::isnan(b.value) || *t.cells[r][c] < b.value)) {
        b.value = *t.cells[r][c];
        b.filling_rate = phi;
      }
    }
    if (std::isnan(b.filling_rate)) continue;  // no run with particles at this speed
    if (b.baseline && *b.baseline > 0 && b.value > 0) {
      b.reduction_db = 20.0 * std::log10(*b.baseline / b.value);
      b.reduction_percent = 100.0 * (1.0 - b.value / *b.baseline);
    }
    t.best.push_back(b);
  }
  return t;
}

}  // namespace pdrig::daq
