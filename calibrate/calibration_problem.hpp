#pragma once
// Evaluation of `pdrig calibrate`'s objective for candidate parameter sets: each
// candidate's case (the case file, its --set overrides and the candidate's values at
// the parameters' key paths) simulated at every measured no-particle speed, the points
// of all candidates of a batch spread over `jobs` threads; each candidate's points are
// then written as a simulated session (by `write_session`: pdrig's is the writer of pdrig sim,
// so every sensor the simulator records is there) into a private temporary folder,
// analysed as pdrig compare does and scored by compare::calibration_objective against
// the measured runs. HDF5 calls stay on the calling thread (Debian's HDF5 is not
// thread-safe). With an ensemble, each candidate is simulated `ensemble` times with the
// ensemble key perturbed by k 1e-9 relative (k = 0..E-1): where the teeth lose contact the
// response is chaotic and such a perturbation gives an independent realisation, elsewhere
// it changes nothing measurable; the realisations' PSDs and mean squares are averaged, so
// the objective converges statistically where one trajectory does not.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "calibrate/calibration_spec.hpp"
#include "compare/calibration_objective.hpp"
#include "sim/case/sim_case.hpp"

namespace pdrig::calibrate {

struct CalibrationProblem {
  std::filesystem::path case_file;
  std::vector<std::string> overrides;            ///< --set, applied before the parameters
  std::vector<CalibrationParameter> parameters;
  compare::SessionAnalysis measured;             ///< the measured no-particle runs only
  std::vector<double> speeds_rpm;                ///< distinct speeds of those runs
  compare::ObjectiveOptions objective;
  config::AnalysisConfig analysis;               ///< applied to both sessions
  int jobs = 1;                                  ///< simulation threads
  /// Members of each candidate's ensemble (docs/calibrate.md, "Chaotic responses"): member
  /// k runs with `ensemble_key` x (1 + k 1e-9); their PSDs (and mean squares) are averaged.
  int ensemble = 1;
  std::string ensemble_key = "gear_pair.load_torque_n_m";
  /// Writes a candidate's points as a simulated session file (the command's writer, so
  /// every sensor the simulator records is there; the library does not depend on app/).
  std::function<void(const std::filesystem::path&, const sim::SimCase&, const std::vector<sim::PointResult>&)>
      write_session;
};

struct Evaluation {
  std::vector<double> u;                 ///< normalised parameters, [0, 1] each
  bool failed = false;
  std::string error;                     ///< why, when failed
  compare::ObjectiveValue objective;     ///< when not failed
  compare::SessionAnalysis simulated;    ///< the candidate's analysed no-particle session
};

class CalibrationEvaluator {
 public:
  explicit CalibrationEvaluator(CalibrationProblem problem);
  virtual ~CalibrationEvaluator();
  CalibrationEvaluator(const CalibrationEvaluator&) = delete;
  CalibrationEvaluator& operator=(const CalibrationEvaluator&) = delete;

  const CalibrationProblem& problem() const { return p_; }
  /// The overrides of a candidate: --set, then "key=value" per parameter.
  std::vector<std::string> overrides_at(const std::vector<double>& u) const;
  /// Simulates and scores every candidate (in parallel). A candidate whose simulation
  /// or analysis throws is returned with failed = true and the message.
  virtual std::vector<Evaluation> evaluate(const std::vector<std::vector<double>>& candidates);
  /// Restricts the objective to these axes (for every later evaluation).
  void set_objective_axes(std::vector<std::string> axes) { p_.objective.axes = std::move(axes); }
  /// The noise model's N per (measured run, axis) (compare::ObjectiveOptions::noise_psd),
  /// for every later evaluation.
  void set_objective_noise_psd(std::map<std::pair<std::string, std::string>, double> n) {
    p_.objective.noise_psd = std::move(n);
  }
  /// Reruns of candidate `u` (docs/calibrate.md, "Chaotic responses"): rerun k = 1..count
  /// is the candidate with the ensemble key x (1 + 1e-9 (k E + i)) for its E members
  /// i = 0..E-1 (E = `ensemble`): where the response is chaotic each is another realisation
  /// of the same model, elsewhere it changes nothing measurable. Empty when the case has no
  /// such number (or for an objective that is not a simulation).
  virtual std::vector<Evaluation> evaluate_reruns(const std::vector<double>& u, int count);
  /// Candidates evaluated so far.
  std::size_t evaluations() const { return count_; }

 protected:
  /// For an objective that is not a simulation (a subclass overrides evaluate and counts
  /// its candidates in count_): the parameters and objective options only, no case loaded.
  CalibrationEvaluator(std::vector<CalibrationParameter> parameters, compare::ObjectiveOptions objective);
  std::size_t count_ = 0;

 private:
  std::vector<Evaluation> evaluate_members(const std::vector<std::vector<double>>& candidates, int member);
  std::vector<Evaluation> evaluate_ensemble(const std::vector<std::vector<double>>& candidates, int first_member);
  CalibrationProblem p_;
  double ensemble_value_ = 0;  ///< the ensemble key's value in the case
  bool has_ensemble_value_ = false;  ///< whether the case has that number (reruns need it)
  sim::SimCase reference_;  ///< the case at its initial values (shares its FE body model)
  std::filesystem::path temp_dir_;
};

}  // namespace pdrig::calibrate
