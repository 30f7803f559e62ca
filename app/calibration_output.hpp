#pragma once
// What `pdrig calibrate` writes and prints (docs/calibrate.md): the calibrated case
// (the case with its --set overrides, the fitted values at their key paths and the
// provenance in case.description, written atomically after it loads as a case), the
// --json document and the text summary.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "calibrate/calibration_fit.hpp"

namespace pdrig::app {

using calibrate::CalibrationProblem;
using calibrate::FitResult;

/// Writes `out` (under a hidden name first, renamed once sim::load_sim_case accepts
/// it from its final folder). Throws ConfigError, leaving no output.
void write_calibrated_case(const std::filesystem::path& out, nlohmann::json case_json, const CalibrationProblem& p,
                           const FitResult& r, const compare::SessionAnalysis& measured, const sim::SimCase& reference);

/// {"parameters": [{key, initial, fitted, lower, upper, std, identifiable, sensitivity, ...}],
///  "objective": {initial, final, noise_floor, ...}, "verdict", "evaluations", ...}
nlohmann::json calibration_json(const CalibrationProblem& p, const FitResult& r);

/// "reaches", "does-not-reach" or "unknown" (no noise floor).
std::string verdict_key(const FitResult& r);
/// Whether the verdict is printed plainly, not as a WARNING: it reaches the floor and the
/// objective is not chaotic (a chaotic fit that reaches what the model repeats gives no std).
bool verdict_is_plain(const FitResult& r);
/// A warning when only one of several local starts ended in the best basin, else "". A
/// warning, not a lower verdict: in the twin bench's 39 three-parameter fits the 6 that
/// reached the floor with a single start in the best basin were all recovered
/// (docs/calibrate.md, "Optimiser").
std::string single_start_warning(const FitResult& r);
/// The verdict in words, naming the runs and axes that carry the excess when it does not reach.
std::string verdict_sentence(const FitResult& r);

/// Parameters, objective and the per-run, per-axis errors before and after, on stdout.
void print_calibration(const CalibrationProblem& p, const FitResult& r, const compare::SessionAnalysis& measured);

}  // namespace pdrig::app
