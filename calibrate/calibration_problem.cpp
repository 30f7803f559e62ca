#include "calibrate/calibration_problem.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <exception>
#include <thread>

#include "config/overrides.hpp"
#include "config/params.hpp"

namespace pdrig::calibrate {

CalibrationEvaluator::CalibrationEvaluator(CalibrationProblem problem) : p_(std::move(problem)) {
  reference_ = sim::load_sim_case(p_.case_file, p_.overrides);
  {
    nlohmann::json j = config::load_json_file(p_.case_file);
    config::apply_overrides(j, p_.overrides, p_.case_file.string());
    const nlohmann::json* v = &j;
    std::string rest = p_.ensemble_key;
    while (v && !rest.empty()) {
      const auto dot = rest.find('.');
      const std::string part = rest.substr(0, dot);
      rest = dot == std::string::npos ? "" : rest.substr(dot + 1);
      if (v->is_object() && v->contains(part)) v = &(*v)[part];
      else if (v->is_array() && !part.empty() && part.find_first_not_of("0123456789") == std::string::npos &&
               std::stoul(part) < v->size()) v = &(*v)[std::stoul(part)];
      else v = nullptr;
    }
    has_ensemble_value_ = v && v->is_number();
    if (!has_ensemble_value_ && p_.ensemble > 1)
      throw config::ConfigError(p_.case_file.string() + ": --ensemble-key " + p_.ensemble_key +
                                ": not a number in the case");
    if (has_ensemble_value_) ensemble_value_ = v->get<double>();
  }
  temp_dir_ = std::filesystem::temp_directory_path() /
              ("pdrig-calibrate-" + std::to_string(::getpid()) + "-" +
               std::to_string(reinterpret_cast<std::uintptr_t>(this) & 0xffffff));
  std::filesystem::create_directories(temp_dir_);
}

CalibrationEvaluator::CalibrationEvaluator(std::vector<CalibrationParameter> parameters,
                                           compare::ObjectiveOptions objective) {
  p_.parameters = std::move(parameters);
  p_.objective = std::move(objective);
}

CalibrationEvaluator::~CalibrationEvaluator() {
  std::error_code ec;
  if (!temp_dir_.empty()) std::filesystem::remove_all(temp_dir_, ec);
}

std::vector<std::string> CalibrationEvaluator::overrides_at(const std::vector<double>& u) const {
  std::vector<std::string> o = p_.overrides;
  for (std::size_t j = 0; j < p_.parameters.size(); ++j)
    o.push_back(override_of(p_.parameters[j].key, p_.parameters[j].value_at(u.at(j))));
  return o;
}

namespace {

/// Averages `add` into `sum` (member `k` of an ensemble, from 0): the PSDs geometrically
/// (the mean of 10 log10 P, which a single realisation, the measurement, scatters around:
/// the log of the arithmetic mean lies above it by Jensen's inequality), the mean squares
/// arithmetically.
void accumulate(compare::SessionAnalysis& sum, const compare::SessionAnalysis& add, std::size_t k) {
  const double w = 1.0 / static_cast<double>(k + 1);
  for (std::size_t r = 0; r < sum.runs.size() && r < add.runs.size(); ++r) {
    auto& a = sum.runs[r];
    const auto& b = add.runs[r];
    for (std::size_t x = 0; x < a.psd.value.size() && x < b.psd.value.size(); ++x)
      for (std::size_t i = 0; i < a.psd.value[x].size() && i < b.psd.value[x].size(); ++i)
        a.psd.value[x][i] = std::pow(a.psd.value[x][i], 1 - w) * std::pow(b.psd.value[x][i], w);
    for (std::size_t x = 0; x < a.axes.size() && x < b.axes.size(); ++x) {
      const double ms = a.axes[x].stats.rms * a.axes[x].stats.rms;
      a.axes[x].stats.rms = std::sqrt(ms + w * (b.axes[x].stats.rms * b.axes[x].stats.rms - ms));
    }
  }
}

}  // namespace

std::vector<Evaluation> CalibrationEvaluator::evaluate(const std::vector<std::vector<double>>& candidates) {
  if (p_.ensemble > 1) return evaluate_ensemble(candidates, 0);
  return evaluate_members(candidates, 0);
}

std::vector<Evaluation> CalibrationEvaluator::evaluate_reruns(const std::vector<double>& u, int count) {
  std::vector<Evaluation> out;
  if (!has_ensemble_value_ || p_.case_file.empty()) return out;
  for (int k = 1; k <= count; ++k) {
    auto e = p_.ensemble > 1 ? evaluate_ensemble({u}, k * p_.ensemble) : evaluate_members({u}, k);
    out.push_back(std::move(e[0]));
  }
  return out;
}

std::vector<Evaluation> CalibrationEvaluator::evaluate_ensemble(const std::vector<std::vector<double>>& candidates,
                                                                int first_member) {
  const std::size_t count = count_;
  std::vector<Evaluation> out;
  for (int k = 0; k < p_.ensemble; ++k) {
    auto member = evaluate_members(candidates, first_member + k);
    if (k == 0) {
      out = std::move(member);
      continue;
    }
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (out[i].failed) continue;
      if (member[i].failed) {
        out[i] = std::move(member[i]);
        continue;
      }
      accumulate(out[i].simulated, member[i].simulated, static_cast<std::size_t>(k));
    }
  }
  count_ = count + candidates.size();
  for (auto& e : out) {
    if (e.failed) continue;
    try {
      e.objective = compare::calibration_objective(p_.measured, e.simulated, p_.objective);
    } catch (const std::exception& x) {
      e.failed = true;
      e.error = x.what();
    }
  }
  return out;
}

std::vector<Evaluation> CalibrationEvaluator::evaluate_members(const std::vector<std::vector<double>>& candidates,
                                                               int member) {
  const std::size_t nc = candidates.size(), ns = p_.speeds_rpm.size();
  std::vector<Evaluation> out(nc);
  std::vector<sim::SimCase> cases(nc);
  for (std::size_t i = 0; i < nc; ++i) {
    out[i].u = candidates[i];
    try {
      auto o = overrides_at(candidates[i]);
      if (member > 0) o.push_back(override_of(p_.ensemble_key, ensemble_value_ * (1 + 1e-9 * member)));
      cases[i] = sim::load_sim_case(p_.case_file, o);
      // The FE body's modal model is built once: candidates that leave the body alone share it.
      if (cases[i].flexible_body && reference_.flexible_body && *cases[i].flexible_body == *reference_.flexible_body)
        cases[i].flexible_cache = reference_.flexible_cache;
    } catch (const std::exception& e) {
      out[i].failed = true;
      out[i].error = e.what();
    }
  }
  // Points of every candidate, spread over the threads.
  std::vector<sim::PointResult> points(nc * ns);
  std::vector<std::string> errors(nc * ns);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t t; (t = next.fetch_add(1)) < nc * ns;) {
      if (out[t / ns].failed) continue;
      try {
        points[t] = sim::simulate_point(cases[t / ns], p_.speeds_rpm[t % ns], 0.0, 1);
      } catch (const std::exception& e) {
        errors[t] = e.what();
      }
    }
  };
  const std::size_t threads = std::max<std::size_t>(1, std::min<std::size_t>(p_.jobs, nc * ns));
  std::vector<std::thread> pool;
  for (std::size_t k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();

  for (std::size_t i = 0; i < nc; ++i) {
    ++count_;
    if (out[i].failed) continue;
    std::vector<sim::PointResult> mine;
    for (std::size_t k = 0; k < ns; ++k) {
      if (!errors[i * ns + k].empty() && !out[i].failed) {
        out[i].failed = true;
        out[i].error = "simulation at " + std::to_string(p_.speeds_rpm[k]) + " rpm: " + errors[i * ns + k];
      }
      mine.push_back(std::move(points[i * ns + k]));
    }
    if (out[i].failed) continue;
    const auto file = temp_dir_ / ("candidate-" + std::to_string(count_) + ".h5");
    try {
      if (!p_.write_session) throw config::ConfigError("calibration: no session writer");
      p_.write_session(file, cases[i], mine);
      out[i].simulated = compare::analyze_session(file, p_.analysis);
      out[i].objective = compare::calibration_objective(p_.measured, out[i].simulated, p_.objective);
    } catch (const std::exception& e) {
      out[i].failed = true;
      out[i].error = e.what();
    }
    std::error_code ec;
    std::filesystem::remove(file, ec);
  }
  return out;
}

}  // namespace pdrig::calibrate
