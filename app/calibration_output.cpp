#include "app/calibration_output.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "app/sim_session.hpp"
#include "config/overrides.hpp"
#include "config/version.hpp"
#include "daq/recording_writer.hpp"

namespace pdrig::app {

using namespace calibrate;

namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string file_digest(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return case_digest(ss.str());
}

std::string g(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string provenance(const CalibrationProblem& p, const FitResult& r, const compare::SessionAnalysis& m,
                       const sim::SimCase& reference) {
  std::string speeds;
  for (double s : p.speeds_rpm) speeds += (speeds.empty() ? "" : ", ") + g(s);
  std::string text = " Calibrated by pdrig calibrate (" + std::string(config::software_version) + ", " +
                     daq::format_utc(daq::utc_now_ns()) + ") on the no-particle runs at " + speeds + " rpm of " +
                     m.path.string() + " (session " + m.info.session_id + ", FNV-1a 64 digest " + file_digest(m.path) +
                     (m.info.synthetic ? ", " + daq::synthetic_label(m.info) : std::string()) +
                     "), starting from " + reference.file + " (case digest " + case_digest(reference.text) + "):";
  for (std::size_t j = 0; j < p.parameters.size(); ++j) {
    const auto& q = p.parameters[j];
    const auto& f = r.parameters[j];
    text += " " + q.key + " " + g(q.initial) + " -> " + g(f.fitted);
    text += f.identifiable ? " (std " + g(f.std) + ")" : " (not identifiable: " + f.note + ")";
    text += j + 1 < p.parameters.size() ? ";" : ".";
  }
  text += " Objective " + g(r.initial.objective.value) + " -> " + g(r.final.objective.value) +
          " dB^2 (docs/calibrate.md), " + std::to_string(r.evaluations) + " evaluations.";
  if (r.has_floor) text += " Noise floor of the objective " + g(r.floor.value) + " dB^2:";
  text += std::string(verdict_is_plain(r) ? " " : " WARNING: ") + verdict_sentence(r) + ".";
  if (const std::string w = single_start_warning(r); !w.empty()) text += " WARNING: " + w + ".";
  return text;
}

}  // namespace

std::string single_start_warning(const FitResult& r) {
  if (r.local_minima.size() < 2 || r.starts_in_best_basin != 1) return "";
  return "only 1 of the " + std::to_string(r.local_minima.size()) +
         " local starts ended in the best basin: it was found once, so a lower one may exist that no start reached "
         "(more --starts or --global-evaluations would tell)";
}

bool verdict_is_plain(const FitResult& r) {
  return r.has_floor && r.verdict.reaches && !(r.has_repeat && r.repeat.chaotic);
}

std::string verdict_key(const FitResult& r) {
  if (!r.has_floor) return "unknown";
  return r.verdict.reaches ? "reaches" : "does-not-reach";
}

std::string verdict_sentence(const FitResult& r) {
  if (!r.has_floor)
    return "the measurement's noise floor could not be computed, so nothing says whether the fit reaches it";
  if (r.has_repeat && r.repeat.chaotic) {
    char b[600];
    std::snprintf(b, sizeof b,
                  "the objective is chaotic at the fitted point (reruns perturbed by 1e-9 relative move it by up to "
                  "%s dB^2, more than the noise floor): judged by what the model can repeat, the reruns' mean %s "
                  "against the noise floor plus the model's own scatter (%s + %s = %s dB^2), %s; no std",
                  g(r.repeat.spread).c_str(), g(r.repeat.repeat_mean).c_str(), g(r.floor.value).c_str(),
                  g(r.repeat.model_scatter).c_str(), g(r.repeat.floor_with_scatter).c_str(),
                  r.verdict.reaches ? "the fit reaches what the model can repeat"
                                    : "it does not: a local minimum or a model that cannot represent these data");
    return b;
  }
  if (r.verdict.reaches) return "the fit reaches the measurement's noise floor";
  std::string s = "it does not: a local minimum or a model that cannot represent these data";
  if (!r.verdict.excess.empty()) {
    s += " (the excess is in";
    for (std::size_t k = 0; k < r.verdict.excess.size() && k < 6; ++k) {
      const auto& e = r.verdict.excess[k];
      s += (k ? ", " : " ") + std::string("run ") + e.measured_run + " axis " + e.axis + " (" + g(e.objective) +
           " against " + g(e.floor) + " dB^2)";
    }
    if (r.verdict.excess.size() > 6) s += ", and " + std::to_string(r.verdict.excess.size() - 6) + " more";
    s += ")";
  }
  return s;
}

void write_calibrated_case(const std::filesystem::path& out, nlohmann::json j, const CalibrationProblem& p,
                           const FitResult& r, const compare::SessionAnalysis& measured, const sim::SimCase& reference) {
  for (std::size_t k = 0; k < p.parameters.size(); ++k)
    config::apply_override(j, override_of(p.parameters[k].key, r.parameters[k].fitted), out.string());
  j["case"]["name"] = j["case"].value("name", std::string("case")) + "-calibrated";
  j["case"]["description"] = j["case"].value("description", std::string()) + provenance(p, r, measured, reference);
  std::string hidden = ".";  // (built step by step: GCC 12 warns falsely on "." + string)
  hidden += out.filename().string();
  hidden += ".partial";
  const std::filesystem::path partial = out.parent_path() / hidden;
  {
    std::ofstream f(partial);
    if (!f) throw config::ConfigError(out.string() + ": cannot write the calibrated case");
    f << j.dump(1) << "\n";
    if (!f) throw config::ConfigError(out.string() + ": writing the calibrated case failed");
  }
  try {
    (void)sim::load_sim_case(partial);  // relative file references resolve from the output's folder
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove(partial, ec);
    throw config::ConfigError(out.string() + ": the calibrated case does not load from its folder (" + e.what() +
                              "); write it next to " + reference.file + " or make its file references absolute");
  }
  std::filesystem::rename(partial, out);
}

nlohmann::json calibration_json(const CalibrationProblem& p, const FitResult& r) {
  nlohmann::json params = nlohmann::json::array();
  for (std::size_t j = 0; j < p.parameters.size(); ++j) {
    const auto& q = p.parameters[j];
    const auto& f = r.parameters[j];
    nlohmann::json e{{"key", q.key},          {"initial", q.initial},
                     {"fitted", f.fitted},    {"lower", q.lower},
                     {"upper", q.upper},      {"std", number_or_null(f.std)},
                     {"identifiable", f.identifiable}, {"sensitivity", number_or_null(f.sensitivity_db)},
                     {"optimum", f.optimum},  {"scale", q.log_scale ? "log" : "linear"},
                     {"std_profile", number_or_null(f.std_profile)},
                     {"std_curvature", number_or_null(f.std_curvature)}};
    e["std_check"] = f.std_check.empty() ? nlohmann::json() : nlohmann::json(f.std_check);
    e["at_bound"] = f.at_bound.empty() ? nlohmann::json() : nlohmann::json(f.at_bound);
    e["trades_off_with"] = f.trades_off_with.empty() ? nlohmann::json() : nlohmann::json(f.trades_off_with);
    if (!f.note.empty()) e["note"] = f.note;
    params.push_back(e);
  }
  nlohmann::json excess = nlohmann::json::array();
  for (const auto& e : r.verdict.excess)
    excess.push_back({{"run", e.measured_run}, {"axis", e.axis}, {"speed_rpm", e.speed_rpm},
                      {"objective", e.objective}, {"noise_floor", e.floor}});
  // Cov_u over the parameters reported with a std (null elsewhere): with the bounds and the
  // scale it gives the joint confidence region (docs/calibrate.md, "Twin experiments").
  nlohmann::json cov = nlohmann::json::array();
  for (std::size_t j = 0; j < p.parameters.size(); ++j) {
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t k = 0; k < p.parameters.size(); ++k)
      row.push_back(j < r.covariance_u.size() ? number_or_null(r.covariance_u[j][k]) : nlohmann::json());
    cov.push_back(row);
  }
  nlohmann::json ends = nlohmann::json::array();
  for (const auto& [f, u] : r.local_minima) ends.push_back(f);
  nlohmann::json objective{{"initial", r.initial.objective.value}, {"final", r.final.objective.value}};
  objective["noise_floor"] = r.has_floor ? nlohmann::json(r.floor.value) : nlohmann::json();
  objective["ratio"] = r.has_floor ? number_or_null(r.verdict.ratio) : nlohmann::json();
  objective["threshold"] = r.has_floor ? number_or_null(r.verdict.threshold) : nlohmann::json();
  // The optimum's reruns (docs/calibrate.md, "Chaotic responses"); with a chaotic objective
  // `ratio` is the reruns' mean over floor_with_scatter.
  objective["reruns"] = r.has_repeat ? nlohmann::json(r.repeat.objectives) : nlohmann::json();
  objective["rerun_spread"] = r.has_repeat ? nlohmann::json(r.repeat.spread) : nlohmann::json();
  objective["chaotic"] = r.has_repeat ? nlohmann::json(r.repeat.chaotic) : nlohmann::json();
  const bool chaotic = r.has_repeat && r.repeat.chaotic;
  objective["model_scatter"] = chaotic ? nlohmann::json(r.repeat.model_scatter) : nlohmann::json();
  objective["repeat_mean"] = chaotic ? nlohmann::json(r.repeat.repeat_mean) : nlohmann::json();
  objective["floor_with_scatter"] = chaotic ? nlohmann::json(r.repeat.floor_with_scatter) : nlohmann::json();
  // The noise added to the simulated PSD (docs/calibrate.md, "Noise model"): the estimate
  // needs the floor's split of the record; without a floor the decile is used.
  objective["noise_model"] = !p.objective.add_noise_floor                     ? "none"
                             : p.objective.estimated_noise && r.has_floor ? "estimated"
                                                                          : "decile";
  return {{"parameters", params},
          {"objective", objective},
          {"verdict", verdict_key(r)},
          {"verdict_text", verdict_sentence(r)},
          {"excess", excess},
          {"covariance_u", cov},
          {"starts",
           {{"count", r.local_minima.size()},
            {"in_best_basin", r.starts_in_best_basin},
            {"ended_at", ends},
            {"warning", single_start_warning(r).empty() ? nlohmann::json() : nlohmann::json(single_start_warning(r))}}},
          {"design_points", r.design_points},
          {"zoom_points", r.zoom_points},
          {"evaluations", r.evaluations}};
}

void print_calibration(const CalibrationProblem& p, const FitResult& r, const compare::SessionAnalysis& m) {
  if (m.info.synthetic)
    std::printf("measured: %s -- %s\n", m.path.c_str(), daq::synthetic_label(m.info).c_str());
  else
    std::printf("measured: %s (session %s)\n", m.path.c_str(), m.info.session_id.c_str());
  std::printf("\n%-48s %12s %12s %12s %12s %12s %10s  %s\n", "parameter", "initial", "fitted", "std", "lower", "upper",
              "sens [dB]", "identifiable");
  for (std::size_t j = 0; j < p.parameters.size(); ++j) {
    const auto& q = p.parameters[j];
    const auto& f = r.parameters[j];
    std::printf("%-48s %12.5g %12.5g %12.4g %12.5g %12.5g %10.3g  %s\n", q.key.c_str(), q.initial, f.fitted, f.std,
                q.lower, q.upper, f.sensitivity_db, f.identifiable ? "yes" : ("NO: " + f.note).c_str());
  }
  for (std::size_t j = 0; j < p.parameters.size(); ++j) {
    const auto& f = r.parameters[j];
    if (f.std_check == "disagrees")
      std::printf("WARNING: %s: the profile of the objective gives a std of %.4g against the curvature's %.4g: "
                  "not identifiable, no std\n",
                  p.parameters[j].key.c_str(), f.std_profile, f.std_curvature);
    else if (f.std_check == "trades-off")
      std::printf("WARNING: %s: it trades off against %s, whose std the profile disputes: not identifiable, no std\n",
                  p.parameters[j].key.c_str(), f.trades_off_with.c_str());
  }
  std::printf("\nobjective %.5g -> %.5g dB^2 (mean over runs and axes of LSD^2 + RMS level error^2)\n",
              r.initial.objective.value, r.final.objective.value);
  if (r.has_floor && r.has_repeat && r.repeat.chaotic)
    std::printf("noise floor %.5g dB^2 (what a perfect model scores on these data); chaotic: the reruns' mean / "
                "(floor + the model's own scatter) = %.3g, threshold %.3g\n",
                r.floor.value, r.verdict.ratio, r.verdict.threshold);
  else if (r.has_floor)
    std::printf("noise floor %.5g dB^2 (what a perfect model scores on these data; final / floor = %.3g, "
                "threshold %.3g)\n",
                r.floor.value, r.verdict.ratio, r.verdict.threshold);
  std::printf("%s%s\n", verdict_is_plain(r) ? "verdict: " : "WARNING: ", verdict_sentence(r).c_str());
  std::printf("local starts: %zu, %zu of them in the best basin\n", r.local_minima.size(), r.starts_in_best_basin);
  if (const std::string w = single_start_warning(r); !w.empty()) std::printf("WARNING: %s\n", w.c_str());
  std::printf("\n%-14s %5s %12s %12s %12s %9s %9s %9s %9s\n", "measured run", "axis", "rms meas", "rms before",
              "rms after", "err0 [%]", "err1 [%]", "LSD0 [dB]", "LSD1 [dB]");
  const auto& g0 = r.initial.objective.groups;
  const auto& g1 = r.final.objective.groups;
  for (std::size_t k = 0; k < g1.size() && k < g0.size(); ++k) {
    const auto& a = g0[k];
    const auto& b = g1[k];
    std::printf("%-14s %5s %12.4g %12.4g %12.4g %9.1f %9.1f %9.2f %9.2f\n", b.measured_run.c_str(), b.axis.c_str(),
                b.rms_measured, a.rms_simulated, b.rms_simulated, 100 * (a.rms_simulated / a.rms_measured - 1),
                100 * (b.rms_simulated / b.rms_measured - 1), a.log_spectral_distance_db, b.log_spectral_distance_db);
  }
}

}  // namespace pdrig::app
