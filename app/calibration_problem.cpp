#include "app/calibration_problem.hpp"

#include <unistd.h>

#include <atomic>
#include <exception>
#include <thread>

#include "app/sim_session.hpp"

namespace pdrig::app {

CalibrationEvaluator::CalibrationEvaluator(CalibrationProblem problem) : p_(std::move(problem)) {
  reference_ = sim::load_sim_case(p_.case_file, p_.overrides);
  temp_dir_ = std::filesystem::temp_directory_path() /
              ("pdrig-calibrate-" + std::to_string(::getpid()) + "-" +
               std::to_string(reinterpret_cast<std::uintptr_t>(this) & 0xffffff));
  std::filesystem::create_directories(temp_dir_);
}

CalibrationEvaluator::~CalibrationEvaluator() {
  std::error_code ec;
  std::filesystem::remove_all(temp_dir_, ec);
}

std::vector<std::string> CalibrationEvaluator::overrides_at(const std::vector<double>& u) const {
  std::vector<std::string> o = p_.overrides;
  for (std::size_t j = 0; j < p_.parameters.size(); ++j)
    o.push_back(override_of(p_.parameters[j].key, p_.parameters[j].value_at(u.at(j))));
  return o;
}

std::vector<Evaluation> CalibrationEvaluator::evaluate(const std::vector<std::vector<double>>& candidates) {
  const std::size_t nc = candidates.size(), ns = p_.speeds_rpm.size();
  std::vector<Evaluation> out(nc);
  std::vector<sim::SimCase> cases(nc);
  for (std::size_t i = 0; i < nc; ++i) {
    out[i].u = candidates[i];
    try {
      cases[i] = sim::load_sim_case(p_.case_file, overrides_at(candidates[i]));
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
      write_sim_session(file, cases[i], mine, "pdrig calibrate");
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

}  // namespace pdrig::app
