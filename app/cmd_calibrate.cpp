// pdrig calibrate: fits uncertain parameters of a simulation case to the measured
// no-particle runs of a session (the reference state of FE model updating, docs/model.md
// section 9) and writes the case with the fitted values; the particle runs are then
// predicted with it, nothing fitted on them. Objective: compare/calibration_objective;
// optimiser and std: calibrate/calibration_fit; schema and definitions: docs/calibrate.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include "calibrate/calibration_fit.hpp"
#include "app/calibration_output.hpp"
#include "app/sim_session.hpp"
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "config/overrides.hpp"

namespace pdrig::app {

using namespace calibrate;

namespace {

const char* usage_text =
    "usage: pdrig calibrate MEASURED.h5 --config CASE.json [--parameter KEY.PATH=LO:HI ...] --out CALIBRATED.json\n"
    "                       [--set K.P=V ...] [--json] [--band LO:HI] [--axes x,y,z] [--jobs N] [options]\n\n"
    "Fits the listed parameters of a simulation case (the --set key paths, array elements by\n"
    "index) within their bounds to the measured session's no-particle runs (filling rate 0) at\n"
    "every speed, on the simulated sensor that pdrig compare pairs with the measured one.\n"
    "The parameters: the case's \"calibration\" object ({\"parameters\": [{\"key\", \"lower\",\n"
    "\"upper\"}, ...]}), then each --parameter (one with a key the case lists replaces its bounds).\n"
    "Objective: per run and axis, the mean squared log-spectral distance of the amplitude\n"
    "spectra over the band plus the squared RMS level error, both in dB (docs/calibrate.md).\n"
    "Optimiser: a global stage (a Sobol design over the bounds and --zoom-levels finer designs round\n"
    "the best candidates), then from each of --starts distinct\n"
    "best candidates a local stage (NLopt's BOBYQA) and a Levenberg-Marquardt refinement on the\n"
    "residuals, in normalised coordinates (logarithmic where the bounds span a decade or more);\n"
    "the lowest objective wins. Each candidate's speeds are simulated\n"
    "in parallel, a Jacobian's candidates all at once. Then the std of each fitted value from the\n"
    "Gauss-Newton curvature scaled by the residual variance; a parameter with near-zero\n"
    "sensitivity is reported as not identifiable and keeps its value. The objective's noise\n"
    "floor (what a perfect model scores, estimated from the measured runs: their noise PSD from\n"
    "two quarters of each record, then replicas of the noisy spectrum scored as a fit is) gives\n"
    "the verdict, \"the fit reaches the measurement's noise floor\" or not (a warning naming the\n"
    "runs and axes with the excess); the std are given only when it reaches, checked against\n"
    "the objective's profile along each parameter. Where reruns of the optimum (the --ensemble-key value\n"
    "perturbed by 1e-9) move the objective by more than the floor, the response is chaotic: the fit is\n"
    "judged by the reruns' mean against the floor plus the model's own scatter, and no std is given.\n"
    "Writes the case with the\n"
    "fitted values and the provenance in case.description; nothing is written on an error.\n"
    "Predict the particle runs with it: pdrig sim --config CALIBRATED.json. Example:\n"
    "  pdrig calibrate recordings/twin-session.h5 --config config/sim/quick.json \\\n"
    "    --parameter gear_pair.driver.bearing_stiffness_n_per_m=1e8:5e9 \\\n"
    "    --parameter gear_pair.mesh_damping_ratio=0.01:0.2 --out calibrated.json";

/// The measured session's no-particle runs; every error names the run and the file.
compare::SessionAnalysis no_particle_runs(const compare::SessionAnalysis& all, const sim::SimCase& c,
                                          std::vector<double>& speeds, const std::vector<double>& only_rpm) {
  compare::SessionAnalysis m = all;
  m.runs.clear();
  std::string seen;
  for (const auto& r : all.runs) {
    const double phi = r.run.filling_rate;
    if (!(std::abs(phi) <= 1e-6)) {
      if (seen.size() < 300) seen += (seen.empty() ? "" : ", ") + r.run.label + " (fill " + std::to_string(phi) + ")";
      continue;
    }
    const std::string what = all.path.string() + ": run " + r.run.label;
    bool wanted = only_rpm.empty();
    for (double s : only_rpm) wanted = wanted || std::abs(s - r.run.speed_rpm) <= 0.5;
    if (!wanted) continue;
    if (!std::isfinite(r.run.speed_rpm))
      throw config::ConfigError(what + ": its speed is unknown, so the case cannot simulate it");
    sim::check_points(c, {r.run.speed_rpm}, {0.0}, what + " cannot be simulated by " + c.file);
    m.runs.push_back(r);
    bool known = false;
    for (double s : speeds) known = known || std::abs(s - r.run.speed_rpm) <= 0.5;
    if (!known) speeds.push_back(r.run.speed_rpm);
  }
  for (double s : only_rpm) {
    bool found = false;
    for (double k : speeds) found = found || std::abs(s - k) <= 0.5;
    char rpm[32];
    std::snprintf(rpm, sizeof rpm, "%g", s);
    if (!found)
      throw config::ConfigError(std::string("--speed-rpm ") + rpm + ": " + all.path.string() +
                                " has no no-particle run at that speed (within 0.5 rpm)");
  }
  if (m.runs.empty())
    throw config::ConfigError(all.path.string() + ": no no-particle run (filling rate 0) to calibrate on; its runs: " +
                              (seen.empty() ? std::string("none") : seen));
  const auto& rig = all.info.rig;
  if (rig.driver_teeth > 0 && rig.driven_teeth > 0 &&
      (rig.driver_teeth != c.driver_teeth || rig.driven_teeth != c.driven_teeth))
    throw config::ConfigError(all.path.string() + ": the rig has " + std::to_string(rig.driver_teeth) + "/" +
                              std::to_string(rig.driven_teeth) + " teeth, the case " + c.file + " " +
                              std::to_string(c.driver_teeth) + "/" + std::to_string(c.driven_teeth) +
                              ": its mesh lines cannot match");
  return m;
}

compare::ObjectiveOptions objective_options(const po::variables_map& vm) {
  compare::ObjectiveOptions o;
  if (vm.count("band")) std::tie(o.band_low_hz, o.band_high_hz) = band_hz(vm["band"].as<std::string>(), "--band");
  o.spectrum_weight = vm["spectrum-weight"].as<double>();
  o.rms_weight = vm["rms-weight"].as<double>();
  o.dynamic_range_db = vm["dynamic-range-db"].as<double>();
  o.noise_margin_db = vm["noise-margin-db"].as<double>();
  o.add_noise_floor = !vm["no-noise-floor"].as<bool>();
  const std::string model = vm["noise-model"].as<std::string>();
  if (model != "estimated" && model != "decile")
    throw config::ConfigError("--noise-model " + model + ": expected estimated or decile");
  o.estimated_noise = model == "estimated";
  if (vm.count("axes")) o.axes = split_list(vm["axes"].as<std::string>(), "--axes");
  if (vm.count("sensor-response")) o.sensor_response = compare::load_sensor_response(vm["sensor-response"].as<std::string>());
  return o;
}

/// Without --axes: the axes whose simulated response is not identically zero at the
/// initial values (today's gear-centre sensor writes z = 0; a zero axis carries no
/// information about the parameters, only a constant penalty).
std::vector<std::string> live_axes(const Evaluation& e, std::vector<std::string>& dropped) {
  std::vector<std::string> live;
  for (const auto& g : e.objective.groups) {
    auto& list = g.rms_simulated > 0 ? live : dropped;
    if (std::find(list.begin(), list.end(), g.axis) == list.end()) list.push_back(g.axis);
  }
  for (const auto& a : live) dropped.erase(std::remove(dropped.begin(), dropped.end(), a), dropped.end());
  return live;
}

po::options_description calibrate_options() {
  po::options_description opts;
  opts.add_options()
    ("measured", po::value<std::vector<std::string>>()->multitoken(), "MEASURED.h5 (the measured session)")
    ("config", po::value<std::string>(), "simulation case (JSON, docs/sim-case.md)")
    ("parameter,p", po::value<std::vector<std::string>>()->composing(),
     "KEY.PATH=LO:HI, a case value to fit within [LO, HI] (repeatable; with the case's \"calibration\" list)")
    ("set", po::value<std::vector<std::string>>()->composing(), "override a case value first, KEY.PATH=JSON (repeatable)")
    ("out,o", po::value<std::string>(), "calibrated case to write (JSON)")
    ("json", po::bool_switch(), "print the result as JSON (docs/calibrate.md)")
    ("band", po::value<std::string>(), "objective band LO:HI [Hz] (default 10 Hz to the common Nyquist)")
    ("speed-rpm", po::value<std::string>(),
     "fit only the no-particle runs at these speeds, N[,N...] [rpm] (default: every speed; e.g. leave out a "
     "speed whose response is chaotic)")
    ("axes", po::value<std::string>(), "axes in the objective (default: those the simulation does not leave at zero)")
    ("spectrum-weight", po::value<double>()->default_value(1.0), "weight on the squared log-spectral distance")
    ("rms-weight", po::value<double>()->default_value(1.0), "weight on the squared RMS level error")
    ("dynamic-range-db", po::value<double>()->default_value(60.0), "spectra floored this far below the measured peak [dB]")
    ("noise-margin-db", po::value<double>()->default_value(10.0),
     "and this far above the measured noise floor (lowest decile of the band) [dB]")
    ("no-noise-floor", po::bool_switch(),
     "compare the simulated PSD as it is, not plus the measurement's noise (see --noise-model)")
    ("noise-model", po::value<std::string>()->default_value("estimated"),
     "the noise added to the simulated PSD: estimated (the measurement's noise PSD from its record's quarters, "
     "as the noise floor estimates it; the decile where a run is too short to split) or decile (the band's "
     "lowest decile, biased high on a response that fills the band)")
    ("sensor-response", po::value<std::string>(),
     "CSV of the measuring sensor's known amplitude response per axis (frequency_hz,x,y,z; e.g. its mounting "
     "resonance): the simulated PSD is compared through it (docs/calibrate.md)")
    ("global-evaluations", po::value<int>()->default_value(0),
     "global stage budget (0: sobol 2^ceil(log2(16 n)), others 15 (n+1); -1: skip)")
    ("local-evaluations", po::value<int>()->default_value(0), "local stage budget per start (0: 15 (n+1); -1: skip)")
    ("refine-iterations", po::value<int>()->default_value(8), "Levenberg-Marquardt iterations after the local stage")
    ("fd-step", po::value<double>()->default_value(0.01),
     "finite-difference step of the Jacobian in normalised coordinates (fraction of each bound range)")
    ("starts", po::value<int>()->default_value(0),
     "local stage and refinement from this many best candidates scored so far (initial and global stage), "
     "each at least 0.1 from the others in normalised coordinates (max norm); 0: 3 + n/3")
    ("zoom-levels", po::value<int>()->default_value(2),
     "adaptive levels after the Sobol design: at level l a Sobol design of --zoom-points points in a box of "
     "half-width (the design's spacing) / 2^l round each of the --starts best distinct candidates (0: none)")
    ("zoom-points", po::value<int>()->default_value(16), "Sobol points per box and zoom level")
    ("reruns", po::value<int>()->default_value(8),
     "reruns at the optimum with --ensemble-key x (1 + 1e-9 k): one that moves the objective by more than the "
     "noise floor marks it chaotic, and the fit is then judged against the floor plus the model's own scatter "
     "(0: none)")
    ("global-algorithm", po::value<std::string>()->default_value("sobol"),
     "global stage: sobol (a Sobol design, simulated in parallel) | NLopt's direct-l (GN_DIRECT_L) | "
     "crs2 (GN_CRS2_LM) | isres (GN_ISRES)")
    ("ensemble", po::value<int>()->default_value(1),
     "simulate each candidate N times, --ensemble-key x (1 + k 1e-9) for k = 0..N-1, and average the PSDs "
     "(chaotic responses: an objective that converges statistically)")
    ("ensemble-key", po::value<std::string>()->default_value("gear_pair.load_torque_n_m"),
     "the case value the ensemble perturbs (not a fitted parameter)")
    ("jobs,j", po::value<int>(), "simulation threads (default: the cores)")
    ("analysis", po::value<std::string>(), "JSON file with an \"analysis\" object for both sessions (config/analysis.json)")
    ("quiet,q", po::bool_switch(), "no progress output");
  return opts;
}

FitOptions fit_options_from(const po::variables_map& vm) {
  FitOptions fo;
  fo.global_evaluations = vm["global-evaluations"].as<int>();
  fo.local_evaluations = vm["local-evaluations"].as<int>();
  fo.global_algorithm = vm["global-algorithm"].as<std::string>();
  fo.refine_iterations = vm["refine-iterations"].as<int>();
  fo.starts = vm["starts"].as<int>();
  fo.fd_step = vm["fd-step"].as<double>();
  fo.zoom_levels = vm["zoom-levels"].as<int>();
  fo.zoom_points = vm["zoom-points"].as<int>();
  fo.reruns = vm["reruns"].as<int>();
  if (fo.reruns < 0) throw config::ConfigError("--reruns " + std::to_string(fo.reruns) + ": expected >= 0");
  if (fo.zoom_levels < 0 || fo.zoom_points < 0)
    throw config::ConfigError("--zoom-levels / --zoom-points: expected >= 0 (0: no adaptive levels)");
  if (!(fo.fd_step > 0 && fo.fd_step <= 0.1))
    throw config::ConfigError("--fd-step " + std::to_string(fo.fd_step) + ": expected in (0, 0.1]");
  if (fo.starts < 0) throw config::ConfigError("--starts " + std::to_string(fo.starts) + ": expected >= 1 (0: automatic)");
  if (fo.global_evaluations < -1 || fo.local_evaluations < -1 || fo.refine_iterations < 0)
    throw config::ConfigError("--global-evaluations / --local-evaluations / --refine-iterations: expected >= 0 "
                              "(-1 skips the global or local stage)");
  return fo;
}

}  // namespace

int run_calibrate(int argc, char** argv) {
  const po::options_description opts = calibrate_options();
  po::positional_options_description pos;
  pos.add("measured", -1);
  auto vm = parse(argc, argv, usage_text, opts, pos);
  if (!vm) return 0;
  if (!vm->count("measured") || (*vm)["measured"].as<std::vector<std::string>>().size() != 1)
    throw config::ConfigError("expected one MEASURED.h5 (see pdrig calibrate --help)");
  if (!vm->count("config")) throw config::ConfigError("--config CASE.json is required");
  if (!vm->count("out")) throw config::ConfigError("--out CALIBRATED.json is required");
  const bool quiet = (*vm)["quiet"].as<bool>();

  CalibrationProblem p;
  p.case_file = (*vm)["config"].as<std::string>();
  if (vm->count("set")) p.overrides = (*vm)["set"].as<std::vector<std::string>>();
  nlohmann::json case_json = config::load_json_file(p.case_file);
  config::apply_overrides(case_json, p.overrides, p.case_file.string());
  const sim::SimCase reference = sim::load_sim_case(p.case_file, p.overrides);
  p.write_session = [](const std::filesystem::path& f, const sim::SimCase& c,
                        const std::vector<sim::PointResult>& points) {
    write_sim_session(f, c, points, "pdrig calibrate");
  };
  p.parameters = calibration_parameters(
      reference.calibration,
      vm->count("parameter") ? (*vm)["parameter"].as<std::vector<std::string>>() : std::vector<std::string>{},
      case_json, p.case_file.string());
  p.objective = objective_options(*vm);
  if (vm->count("analysis")) {
    config::Params a = config::Params::load_file((*vm)["analysis"].as<std::string>());
    p.analysis = config::AnalysisConfig::load(a.child("analysis"));
    a.finish();
  }
  p.jobs = vm->count("jobs") ? (*vm)["jobs"].as<int>() : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (p.jobs < 1) throw config::ConfigError("--jobs: must be >= 1");
  p.ensemble = (*vm)["ensemble"].as<int>();
  p.ensemble_key = (*vm)["ensemble-key"].as<std::string>();
  if (p.ensemble < 1) throw config::ConfigError("--ensemble " + std::to_string(p.ensemble) + ": expected >= 1");
  for (const auto& q : p.parameters)
    if (q.key == p.ensemble_key)
      throw config::ConfigError("--ensemble-key " + p.ensemble_key + ": it is a fitted parameter; perturb another value");
  const FitOptions fo = fit_options_from(*vm);
  const std::filesystem::path measured_file = (*vm)["measured"].as<std::vector<std::string>>()[0];
  Progress progress(!quiet);
  const compare::SessionAnalysis all = compare::analyze_session(measured_file, p.analysis);
  const std::vector<double> only_rpm =
      vm->count("speed-rpm") ? number_list((*vm)["speed-rpm"].as<std::string>(), "--speed-rpm") : std::vector<double>{};
  p.measured = no_particle_runs(all, reference, p.speeds_rpm, only_rpm);
  const auto wall0 = std::chrono::steady_clock::now();
  auto say = [&](const std::string& line) {
    progress.done();
    if (!quiet) std::fprintf(stderr, "pdrig calibrate: %s\n", line.c_str());
  };
  say(std::to_string(p.parameters.size()) + " parameter(s), " + std::to_string(p.measured.runs.size()) +
      " no-particle run(s) at " + std::to_string(p.speeds_rpm.size()) + " speed(s), " + std::to_string(p.jobs) +
      " thread(s)" + (all.info.synthetic ? "; the measured session is " + daq::synthetic_label(all.info) : std::string()));

  CalibrationEvaluator ev(p);
  if (p.objective.axes.empty()) {
    std::vector<double> u0;
    for (const auto& q : p.parameters) u0.push_back(q.u_of(q.initial));
    const Evaluation e0 = std::move(ev.evaluate({u0})[0]);
    if (e0.failed) throw config::ConfigError("the case at its initial values: " + e0.error);
    std::vector<std::string> dropped;
    p.objective.axes = live_axes(e0, dropped);
    if (p.objective.axes.empty()) throw config::ConfigError("the simulated response is zero on every axis");
    for (const auto& a : dropped) say("axis " + a + " left out: the simulated response is zero on it");
    ev.set_objective_axes(p.objective.axes);
  }
  // The objective's noise floor, estimated from the measured runs (docs/calibrate.md).
  std::optional<compare::NoiseFloor> floor;
  try {
    floor = compare::measurement_noise_floor(p.measured, p.analysis, p.objective);
    char b[160];
    std::snprintf(b, sizeof b, "noise floor of the objective %.4g dB^2 (%.0f degrees of freedom)", floor->value,
                  floor->dof);
    say(b);
    ev.set_objective_noise_psd(compare::with_estimated_noise(p.objective, *floor).noise_psd);
  } catch (const config::ConfigError& e) {
    say(std::string("WARNING: no noise floor, so no verdict: ") + e.what());
  }
  std::string last_stage;
  const FitResult r = fit_parameters(ev, fo, [&](const std::string& stage, std::size_t n, double best) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (stage != last_stage) say(stage + " stage from evaluation " + std::to_string(n));
    last_stage = stage;
    char line[200];
    std::snprintf(line, sizeof line, "%s: %zu evaluations, best objective %.5g dB^2, %.1f s", stage.c_str(), n, best, wall);
    progress.update(line);
  }, floor ? &*floor : nullptr);
  progress.done();
  {
    std::string ends;
    for (const auto& [f, u] : r.local_minima) {
      char b[40];
      std::snprintf(b, sizeof b, "%s%.4g", ends.empty() ? "" : ", ", f);
      ends += b;
    }
    say("local starts ended at objective " + ends + " dB^2; the lowest is kept (" +
        std::to_string(r.starts_in_best_basin) + " of " + std::to_string(r.local_minima.size()) +
        " in the best basin)");
    if (!verdict_is_plain(r)) say("WARNING: " + verdict_sentence(r));
    if (const std::string w = single_start_warning(r); !w.empty()) say("WARNING: " + w);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

  const std::filesystem::path out = (*vm)["out"].as<std::string>();
  write_calibrated_case(out, case_json, p, r, all, reference);
  if ((*vm)["json"].as<bool>()) {
    std::cout << calibration_json(p, r).dump(1) << "\n";
  } else {
    print_calibration(p, r, all);
    std::printf("wrote %s (%zu evaluations, %.1f s wall). Predict the particle runs: pdrig sim --config %s --out SIM.h5\n",
                out.string().c_str(), r.evaluations, wall, out.string().c_str());
  }
  if (!quiet)
    std::fprintf(stderr, "pdrig calibrate: %zu evaluations in %.1f s wall\n", r.evaluations, wall);
  return 0;
}

}  // namespace pdrig::app
