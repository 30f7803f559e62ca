// `pdrig calibrate` (docs/calibrate.md).
// Identifiability (issue 14): a stand-in "measured" session is the quick case's gear pair
// simulated with known parameters, driver bearing stiffness x 1.6 (8e8 N/m), mesh damping
// x 0.6 (0.03) and the driver housing seat's resonance along the line of action moved up
// 15 % (f = sqrt(k / m) / (2 pi): stiffness x 1.15^2, 4e9 -> 5.29e9 N/m, 1.59 -> 1.83 kHz),
// plus white measurement noise (2 % of each axis' RMS, make_measured.py) at 300 and 600 rpm
// on the bearing-cap sensor behind the housing. Calibrating the nominal case on it (the
// three listed in the case's "calibration" object, a fourth by --parameter) must recover
// each, the error within two of its reported std (a 95 % interval for a Gaussian estimate;
// one std would fail one parameter in three by chance alone), the std small enough
// (< 10 % of the value) for the check to mean something. The case sets every value the
// test depends on (the three nominal values, the load, no FE body) rather than take them
// from config/sim/quick.json. Its load is 1200 N m (quick.json: 600): at 600 N m and mesh
// damping 0.03 the teeth lose contact (backlash) and the response is chaotic: a change of
// the damping by 3e-7 relative moves the objective from 0.014 to 2.1 dB^2, so no fit can
// pin it (docs/calibrate.md, "Backlash"); at 1200 N m the pair stays in contact and the
// objective is a smooth well around the truth. A parameter with no effect on the
// no-particle runs (the damper's stiffness scale: the DEM runs only with particles) must be
// reported as not identifiable, with a near-zero sensitivity and no std, and keep its value.
// A parameter whose optimum is stopped by a bound is flagged, not called identified.
// Bad input: each case exits 1 naming the run or key, and writes no output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <tuple>
#include <vector>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.hpp"

using nlohmann::json;
using pdrig::test::run_command;

namespace {

const std::string pdrig_exe = PDRIG_BINARY;
const std::string source_dir = PDRIG_SOURCE_DIR;
const std::string python = PDRIG_PYTHON;
const std::string make_measured = source_dir + "/tests/verification/calibrate/make_measured.py";

constexpr double k_nominal = 5e8, zeta_nominal = 0.05, housing_k_nominal = 4e9;
constexpr double k_true = 1.6 * k_nominal, zeta_true = 0.6 * zeta_nominal,
                 housing_k_true = 1.15 * 1.15 * housing_k_nominal;
const std::string k_key = "gear_pair.driver.bearing_stiffness_n_per_m", zeta_key = "gear_pair.mesh_damping_ratio",
                  housing_key = "housing.driver.stiffness_n_per_m.1";

/// The quick case, short: 0.16 s recorded after half a revolution (about 0.05-0.1 s of
/// wall time per no-particle point), at the nominal values above, 1200 N m, no FE body.
json short_case() {
  std::ifstream in(source_dir + "/config/sim/quick.json");
  json c = json::parse(in);
  c["output"]["duration_s"] = 0.16;
  c["output"]["warmup_revolutions"] = 0.5;
  c["runs"]["speeds_rpm"] = json::array({300, 600});
  c["runs"]["filling_rates"] = json::array({0});
  c["gear_pair"]["load_torque_n_m"] = 1200;
  c["gear_pair"]["driver"]["bearing_stiffness_n_per_m"] = k_nominal;
  c["gear_pair"]["mesh_damping_ratio"] = zeta_nominal;
  c["housing"]["driver"]["mass_kg"] = 40;
  c["housing"]["driver"]["stiffness_n_per_m"][1] = housing_k_nominal;
  c["housing"]["sensor"]["housing"] = "driver";
  c.erase("flexible_body");
  return c;
}

std::string write(const pdrig::test::TempDir& dir, const std::string& name, const json& j) {
  const auto p = dir / name;
  std::ofstream(p) << j.dump(1);
  return p.string();
}

/// A "measured" session: `c` simulated, then noise added by the h5py script.
std::string measured_session(const pdrig::test::TempDir& dir, const json& c, const std::string& extra = "") {
  const std::string sim = (dir / "truth-sim.h5").string(), out = (dir / "measured.h5").string();
  run_command(pdrig_exe + " sim --quiet --config " + write(dir, "truth.json", c) + " --out " + sim + " > /dev/null");
  run_command(python + " " + make_measured + " " + sim + " " + out + " --noise 0.02 --seed 7 " + extra);
  return out;
}

const json* find_parameter(const json& r, const std::string& key) {
  for (const json& p : r["parameters"])
    if (p["key"] == key) return &p;
  return nullptr;
}

}  // namespace

TEST(Calibrate, recovers_known_parameters_with_covering_std_and_flags_the_one_without_effect) {
  pdrig::test::TempDir dir;
  json truth = short_case();
  truth["gear_pair"]["driver"]["bearing_stiffness_n_per_m"] = k_true;
  truth["gear_pair"]["mesh_damping_ratio"] = zeta_true;
  truth["housing"]["driver"]["stiffness_n_per_m"][1] = housing_k_true;
  const std::string measured = measured_session(dir, truth);
  json nominal_case = short_case();
  nominal_case["calibration"] = {
      {"description", "the rig's uncertain values (issue 14's identifiability test)"},
      {"parameters", json::array({{{"key", k_key}, {"lower", 1e8}, {"upper", 5e9}},
                                  {{"key", zeta_key}, {"lower", 0.01}, {"upper", 0.2}},
                                  {{"key", housing_key}, {"lower", 1e9}, {"upper", 2e10}}})}};
  const std::string nominal = write(dir, "nominal.json", nominal_case);
  const std::string out = (dir / "calibrated.json").string();
  const json r = json::parse(run_command(pdrig_exe + " calibrate --quiet --json " + measured +
                                         " --config " + nominal + " --out " + out +
                                         " --parameter damper.stiffness_scale=1e-4:1e-2"));
  ASSERT_EQ(r["parameters"].size(), 4u) << r.dump(1);
  // The case's list in its order, then the --parameter.
  EXPECT_EQ(r["parameters"][0]["key"], k_key);
  EXPECT_EQ(r["parameters"][2]["key"], housing_key);
  EXPECT_EQ(r["parameters"][3]["key"], "damper.stiffness_scale");
  EXPECT_LT(r["objective"]["final"].get<double>(), r["objective"]["initial"].get<double>());
  EXPECT_GT(r["evaluations"].get<int>(), 10);
  // The truth is in the model, so the fit reaches the measurement's noise floor: the
  // halves of the measured runs against each other (docs/calibrate.md, "Noise floor").
  EXPECT_EQ(r["verdict"], "reaches") << r.dump(1);
  EXPECT_GT(r["objective"]["noise_floor"].get<double>(), 0) << r.dump(1);
  EXPECT_LE(r["objective"]["final"].get<double>(),
            r["objective"]["threshold"].get<double>() * r["objective"]["noise_floor"].get<double>());
  EXPECT_GE(r["starts"]["in_best_basin"].get<int>(), 1) << r.dump(1);

  const json written = json::parse(std::ifstream(out));
  for (auto [key, truth_value] : {std::pair<std::string, double>{k_key, k_true},
                                  {zeta_key, zeta_true},
                                  {housing_key, housing_k_true}}) {
    const json* p = find_parameter(r, key);
    ASSERT_TRUE(p) << key;
    const double fitted = (*p)["fitted"].get<double>();
    ASSERT_TRUE((*p)["std"].is_number()) << p->dump();
    const double std = (*p)["std"].get<double>();
    EXPECT_TRUE((*p)["identifiable"].get<bool>()) << p->dump();
    EXPECT_LE(std::abs(fitted - truth_value), 2 * std) << key << ": fitted " << fitted << " true " << truth_value;
    EXPECT_LT(std, 0.1 * truth_value) << key;
    EXPECT_GT(std, 0) << key;
    EXPECT_LT(std::abs(fitted / truth_value - 1), 0.1) << key << ": fitted " << fitted << " true " << truth_value;
    // In a smooth well the objective's profile along the parameter gives the same std.
    EXPECT_EQ((*p)["std_check"], "agrees") << p->dump();
  }
  EXPECT_DOUBLE_EQ(written["gear_pair"]["driver"]["bearing_stiffness_n_per_m"].get<double>(),
                   (*find_parameter(r, k_key))["fitted"].get<double>());
  EXPECT_DOUBLE_EQ(written["gear_pair"]["mesh_damping_ratio"].get<double>(),
                   (*find_parameter(r, zeta_key))["fitted"].get<double>());
  EXPECT_DOUBLE_EQ(written["housing"]["driver"]["stiffness_n_per_m"][1].get<double>(),
                   (*find_parameter(r, housing_key))["fitted"].get<double>());
  // The written case keeps its calibration list (it can be calibrated again).
  EXPECT_EQ(written["calibration"], nominal_case["calibration"]);

  const json* none = find_parameter(r, "damper.stiffness_scale");
  ASSERT_TRUE(none);
  EXPECT_FALSE((*none)["identifiable"].get<bool>()) << none->dump();
  EXPECT_TRUE((*none)["std"].is_null()) << none->dump();
  EXPECT_LT((*none)["sensitivity"].get<double>(), 1e-3) << none->dump();
  EXPECT_EQ((*none)["fitted"].get<double>(), 0.001);
  EXPECT_EQ(written["damper"]["stiffness_scale"].get<double>(), 0.001);
  EXPECT_NE(written["case"]["description"].get<std::string>().find("Calibrated by pdrig calibrate"), std::string::npos);

  // The written case is a case: pdrig sim runs it; the report shows it against the
  // nominal case's simulation (docs/report.md, spectra-<rpm>rpm-calibration), and the
  // calibrated vector RMS is nearer the measured one than the nominal one at both speeds.
  const std::string after = (dir / "after.h5").string(), before = (dir / "before.h5").string();
  run_command(pdrig_exe + " sim --quiet --config " + out + " --out " + after + " > /dev/null");
  run_command(pdrig_exe + " sim --quiet --config " + nominal + " --out " + before + " > /dev/null");
  run_command(pdrig_exe + " report --quiet " + measured + " --sim " + after + " --uncalibrated-sim " + before +
              " --out " + (dir / "report").string() + " > /dev/null");
  const json rep = json::parse(std::ifstream(dir / "report" / "report.json"));
  int figures = 0;
  for (const json& f : rep["figures"]) {
    if (f["name"].get<std::string>().find("-calibration") == std::string::npos) continue;
    ++figures;
    ASSERT_EQ(f["series"].size(), 3u) << f["name"];
    EXPECT_EQ(f["series"][0]["name"], "measured 0 %");
    EXPECT_EQ(f["series"][1]["name"], "simulated 0 % before calibration");
    EXPECT_EQ(f["series"][2]["name"], "simulated 0 % after calibration");
  }
  EXPECT_EQ(figures, 2);
  auto vector_rms = [&](const char* side, std::size_t i) {
    return rep[side]["analysis_runs"][i]["vector_rms"].get<double>();
  };
  for (std::size_t i = 0; i < 2; ++i)
    EXPECT_LT(std::abs(vector_rms("simulated", i) - vector_rms("measured", i)),
              std::abs(vector_rms("uncalibrated", i) - vector_rms("measured", i))) << "run " << i;
}

// Twin experiments (issue 26; bench/calibrate/twin_bench.py draws 20 per case): true
// values drawn at random within the bounds (fixed seed, u uniform in [0.1, 0.9] of the
// normalised bounds, all log scale), simulated, 2 % noise added, calibrated from the
// nominal case. A fit either says it did not find the best fit (verdict not "reaches") or
// each parameter with a std covers its truth within 2 std (a 95 % interval for a Gaussian
// estimate: with exact std, all six of two fits are covered with probability 0.95^6 = 0.74;
// the seed is fixed, so the outcome is too). Wrong and unflagged (the verdict "reaches"
// and a truth outside 2 std, as issue 26's fit 560 std off) must not happen, and at least
// one of the two must be recovered.
TEST(Calibrate, twin_experiments_at_random_true_values_are_recovered_or_flagged) {
  std::mt19937 rng(26);
  std::uniform_real_distribution<double> unit(0.1, 0.9);
  const std::vector<std::tuple<std::string, double, double>> bounds = {
      {k_key, 1e8, 5e9}, {zeta_key, 0.01, 0.2}, {housing_key, 1e9, 2e10}};
  int recovered = 0;
  for (int draw = 0; draw < 2; ++draw) {
    pdrig::test::TempDir dir;
    json truth = short_case();
    std::vector<double> true_value;
    std::string params;
    for (const auto& [key, lo, hi] : bounds) {
      true_value.push_back(lo * std::pow(hi / lo, unit(rng)));
      params += " --parameter " + key + "=" + std::to_string(lo) + ":" + std::to_string(hi);
    }
    truth["gear_pair"]["driver"]["bearing_stiffness_n_per_m"] = true_value[0];
    truth["gear_pair"]["mesh_damping_ratio"] = true_value[1];
    truth["housing"]["driver"]["stiffness_n_per_m"][1] = true_value[2];
    const std::string measured = measured_session(dir, truth);
    const std::string nominal = write(dir, "nominal.json", short_case());
    const json r = json::parse(run_command(pdrig_exe + " calibrate --quiet --json " + measured + " --config " +
                                           nominal + " --out " + (dir / "calibrated.json").string() + params));
    if (r["verdict"] != "reaches") continue;  // flagged: the fit says it is not the best fit
    bool all = true;
    for (std::size_t j = 0; j < bounds.size(); ++j) {
      const json& p = r["parameters"][j];
      if (!p["std"].is_number()) {
        all = false;  // flagged per parameter (not identifiable), not wrong
        continue;
      }
      const double err = std::abs(p["fitted"].get<double>() - true_value[j]);
      EXPECT_LE(err, 2 * p["std"].get<double>())
          << "draw " << draw << ": " << p.dump() << " true " << true_value[j] << " (verdict reaches: wrong, unflagged)";
      all = all && err <= 2 * p["std"].get<double>();
    }
    recovered += all;
  }
  EXPECT_GE(recovered, 1) << "neither random draw recovered";
}

// A bound that excludes the truth: the mesh damping ratio is 0.03 in the "measured" session
// and the bounds start at 0.04. Less damping raises every mesh-harmonic response (at 1200 N m
// the pair stays in contact, so the objective falls monotonically towards the truth), so
// the fit must end on the lower bound and say so (identifiable false, at_bound "lower", a
// note naming the bounds), not report the bound as a fitted value with a small std.
TEST(Calibrate, a_parameter_stopped_by_its_bound_is_flagged_not_identified) {
  pdrig::test::TempDir dir;
  json truth = short_case();
  truth["gear_pair"]["mesh_damping_ratio"] = zeta_true;
  const std::string measured = measured_session(dir, truth);
  const std::string nominal = write(dir, "nominal.json", short_case());  // 0.05: inside the bounds
  const std::string out = (dir / "calibrated.json").string();
  const json r = json::parse(run_command(pdrig_exe + " calibrate --quiet --json " + measured + " --config " +
                                         nominal + " --out " + out + " --parameter " + zeta_key + "=0.04:0.2"));
  ASSERT_EQ(r["parameters"].size(), 1u) << r.dump(1);
  const json& p = r["parameters"][0];
  EXPECT_NEAR(p["optimum"].get<double>(), 0.04, 0.04 * 1e-2) << p.dump();
  EXPECT_FALSE(p["identifiable"].get<bool>()) << p.dump();
  EXPECT_EQ(p["at_bound"], "lower") << p.dump();
  EXPECT_NE(p.value("note", std::string()).find("lower bound"), std::string::npos) << p.dump();
  // The bound keeps the model from the data: the fit cannot reach the noise floor, says
  // so, and gives no std.
  EXPECT_EQ(r["verdict"], "does-not-reach") << r.dump(1);
  EXPECT_TRUE(p["std"].is_null()) << p.dump();
  EXPECT_NE(p.value("note", std::string()).find("does not reach the measurement's noise floor"), std::string::npos);
  // The written case holds the optimum (the bound); its provenance says why it is not identifiable.
  const json written = json::parse(std::ifstream(out));
  EXPECT_DOUBLE_EQ(written["gear_pair"]["mesh_damping_ratio"].get<double>(), p["fitted"].get<double>());
  EXPECT_NE(written["case"]["description"].get<std::string>().find("not identifiable: on its lower bound"),
            std::string::npos);
  EXPECT_NE(written["case"]["description"].get<std::string>().find(
                "WARNING: it does not: a local minimum or a model that cannot represent these data"),
            std::string::npos);
}

namespace {

struct Failure {
  int code = 0;
  std::string message;
  bool wrote = false;
};

Failure calibrate_fails(const pdrig::test::TempDir& dir, const std::string& measured, const std::string& config,
                        const std::string& parameters) {
  const auto out = dir / "never.json";
  Failure f;
  f.message = run_command(pdrig_exe + " calibrate --quiet " + measured + " --config " + config + " --out " +
                              out.string() + " " + parameters + " 2>&1",
                          &f.code);
  f.wrote = std::filesystem::exists(out);
  return f;
}

}  // namespace

TEST(Calibrate, bad_input_names_the_run_or_key_and_writes_nothing) {
  pdrig::test::TempDir dir;
  const json c = short_case();
  const std::string cfg = write(dir, "case.json", c);
  const std::string ok = " --parameter gear_pair.mesh_damping_ratio=0.01:0.2";
  const std::string sim = (dir / "sim.h5").string();
  run_command(pdrig_exe + " sim --quiet --config " + cfg + " --out " + sim + " > /dev/null");
  auto variant = [&](const std::string& name, const std::string& edits) {
    const std::string out = (dir / name).string();
    run_command(python + " " + make_measured + " " + sim + " " + out + " --noise 0.01 " + edits);
    return out;
  };
  const std::string good = variant("good.h5", "");
  // make_measured.py keeps the bearing-cap sensor's runs (of the two sensors' four) and
  // /runs' count says so (docs/recording-format.md).
  EXPECT_EQ(run_command(python + " -c \"import h5py; f = h5py.File('" + good +
                        "', 'r'); print(int(f['runs'].attrs['count']), len(f['runs']))\""),
            "2 2\n");

  // Exit 1, every expected text in the message, no output file.
  auto refused = [&](const std::string& measured, const std::string& parameters,
                     const std::vector<std::string>& texts) {
    const Failure f = calibrate_fails(dir, measured, cfg, parameters);
    EXPECT_EQ(f.code, 1) << f.message;
    for (const auto& t : texts) EXPECT_NE(f.message.find(t), std::string::npos) << t << "\n" << f.message;
    EXPECT_FALSE(f.wrote) << parameters;
  };
  // A session without no-particle runs: both runs marked 50 %.
  refused(variant("filled.h5", "--set-run 0 filling_rate 0.5 --set-run 1 filling_rate 0.5"), ok,
          {"no no-particle run (filling rate 0)", "300rpm-0%"});
  // A run at a speed the case cannot produce (the case takes speeds in (0, 1e5) rpm), and
  // one whose speed is unknown.
  refused(variant("fast.h5", "--set-run 1 speed_rpm 200000"), ok, {"run 600rpm-0%", "speed 200000"});
  refused(variant("unknown.h5", "--set-run 0 speed_rpm nan"), ok, {"run 300rpm-0%: its speed is unknown"});
  // A key path that is not a number in the case, and one that is not there.
  refused(good, "--parameter gear_pair.mesh_stiffness.model=1:2",
          {"--parameter gear_pair.mesh_stiffness.model: the case's value \"iso6336\" is not a number"});
  refused(good, "--parameter gear_pair.driver.bearing_stifness_n_per_m=1e8:1e9",
          {"no key gear_pair.driver.bearing_stifness_n_per_m in the case"});
  // Bounds that do not contain the case's value, and inverted bounds.
  refused(good, "--parameter gear_pair.mesh_damping_ratio=0.1:0.2",
          {"--parameter gear_pair.mesh_damping_ratio: bounds 0.1:0.2 do not contain the case's value 0.05"});
  refused(good, "--parameter gear_pair.driver.bearing_stiffness_n_per_m=5e9:1e8",
          {"--parameter gear_pair.driver.bearing_stiffness_n_per_m: bounds 5e+09:1e+08 are inverted"});
  // A key given twice.
  refused(good, ok + ok, {"--parameter gear_pair.mesh_damping_ratio: given twice"});
}

// The case's "calibration" object (docs/calibrate.md): pdrig sim ignores it; each bad
// entry is refused by pdrig calibrate naming the entry and key, before anything is
// simulated, and nothing is written; without it and without --parameter there is nothing to fit.
TEST(Calibrate, case_calibration_object_bad_entries_are_named_and_write_nothing) {
  pdrig::test::TempDir dir;
  json c = short_case();
  c["runs"]["speeds_rpm"] = json::array({300});
  c["calibration"] = {{"description", "bounds from the bearing maker's catalogue"},
                      {"parameters", json::array({{{"key", "gear_pair.driver.bearing_stiffness_n_per_m"},
                                                   {"lower", 1e8}, {"upper", 5e9}}})}};
  const std::string cfg = write(dir, "case.json", c);
  const std::string sim = (dir / "sim.h5").string();
  run_command(pdrig_exe + " sim --quiet --config " + cfg + " --out " + sim + " > /dev/null");
  const std::string measured = (dir / "measured.h5").string();
  run_command(python + " " + make_measured + " " + sim + " " + measured + " --noise 0.01");

  auto refused = [&](const json& calibration, const std::string& parameters, const std::vector<std::string>& texts) {
    json bad = c;
    if (calibration.is_null()) bad.erase("calibration");
    else bad["calibration"] = calibration;
    const Failure f = calibrate_fails(dir, measured, write(dir, "bad.json", bad), parameters);
    EXPECT_EQ(f.code, 1) << f.message;
    for (const auto& t : texts) EXPECT_NE(f.message.find(t), std::string::npos) << t << "\n" << f.message;
    EXPECT_FALSE(f.wrote) << calibration.dump();
  };
  auto entry = [](const std::string& key, double lower, double upper) {
    return json{{"key", key}, {"lower", lower}, {"upper", upper}};
  };
  const json k = entry("gear_pair.driver.bearing_stiffness_n_per_m", 1e8, 5e9);
  refused({{"parameters", {k, entry("gear_pair.mesh_damping_ratio", 0.2, 0.01)}}}, "",
          {"calibration.parameters[1] (gear_pair.mesh_damping_ratio): lower 0.2 >= upper 0.01: bounds inverted"});
  refused({{"parameters", {k, entry("gear_pair.mesh_damping_ratio", 0.1, 0.2)}}}, "",
          {"calibration.parameters[1] (gear_pair.mesh_damping_ratio): bounds 0.1:0.2 do not contain the case's value "
           "0.05"});
  refused({{"parameters", {entry("gear_pair.mesh_stiffness.model", 1, 2)}}}, "",
          {"calibration.parameters[0] (gear_pair.mesh_stiffness.model): the case's value \"iso6336\" is not a number"});
  refused({{"parameters", {entry("gear_pair.driver.bearing_stifness_n_per_m", 1e8, 5e9)}}}, "",
          {"calibration.parameters[0] (gear_pair.driver.bearing_stifness_n_per_m): no key "
           "gear_pair.driver.bearing_stifness_n_per_m in the case"});
  refused({{"parameters", {k, k}}}, "",
          {"calibration.parameters[1]: key gear_pair.driver.bearing_stiffness_n_per_m is listed twice"});
  refused({{"parameters", {{{"key", "gear_pair.mesh_damping_ratio"}, {"lower", 0.01}}}}}, "",
          {"calibration.parameters[0].upper: required key is missing"});
  refused({{"parameters", {{{"key", "gear_pair.mesh_damping_ratio"}, {"lower", 0.01}, {"upper", 0.2}, {"scale", "log"}}}}},
          "", {"unknown key(s) calibration.parameters[0].scale"});
  refused({{"parameters", json::array()}}, "", {"calibration.parameters: empty"});
  refused({{"parameter", {k}}}, "", {"calibration.parameters: required key is missing"});
  refused(nullptr, "", {"nothing to fit", "--parameter", "\"calibration\" object"});
  // A --parameter naming a key the case lists replaces its bounds, and is checked as such.
  refused({{"parameters", {k}}}, "--parameter gear_pair.driver.bearing_stiffness_n_per_m=6e8:1e9",
          {"--parameter gear_pair.driver.bearing_stiffness_n_per_m: bounds 6e+08:1e+09 do not contain the case's "
           "value 5e+08"});
}

namespace {

/// bench/calibrate/calibrate_bench.sh's cases, built as it builds them: config/sim/quick.json
/// at 300/600/1000 rpm, 0.16 s after half a revolution, no FE body, 1200 N m (`nominal`);
/// `truth` with five values changed (driver bearing x 1.6, mesh damping x 0.6, the driver
/// housing seat's stiffness x 1.15^2, first transmission-error order x 1.3, driven bearing x 0.8).
json bench_case(bool truth) {
  std::ifstream in(source_dir + "/config/sim/quick.json");
  json c = json::parse(in);
  c["runs"] = {{"speeds_rpm", {300, 600, 1000}}, {"filling_rates", {0}}};
  c["output"]["duration_s"] = 0.16;
  c["output"]["warmup_revolutions"] = 0.5;
  c.erase("flexible_body");
  json& g = c["gear_pair"];
  g["load_torque_n_m"] = 1200;
  if (truth) {
    g["driver"]["bearing_stiffness_n_per_m"] = g["driver"]["bearing_stiffness_n_per_m"].get<double>() * 1.6;
    g["mesh_damping_ratio"] = g["mesh_damping_ratio"].get<double>() * 0.6;
    c["housing"]["driver"]["stiffness_n_per_m"][1] = c["housing"]["driver"]["stiffness_n_per_m"][1].get<double>() * 1.15 * 1.15;
    g["transmission_error"][0]["amplitude_um"] = g["transmission_error"][0]["amplitude_um"].get<double>() * 1.3;
    g["driven"]["bearing_stiffness_n_per_m"] = g["driven"]["bearing_stiffness_n_per_m"].get<double>() * 0.8;
  }
  return c;
}

/// pdrig calibrate of `c` on `measured` with no fit (one parameter listed, no global,
/// local or refinement stage): the objective of `c` itself, its floor and verdict.
json score_without_fit(const pdrig::test::TempDir& dir, const std::string& measured, const json& c) {
  return json::parse(run_command(pdrig_exe + " calibrate --quiet --json " + measured + " --config " +
                                 write(dir, "scored.json", c) + " --out " + (dir / "scored-out.json").string() +
                                 " --parameter gear_pair.mesh_damping_ratio=0.01:0.2 --global-evaluations -1"
                                 " --local-evaluations -1 --refine-iterations 0"));
}

}  // namespace

// The noise floor estimates what a perfect model scores (docs/calibrate.md, "Noise floor"),
// checked on the twin whose truth is known: the 6-parameter bench's measured session (the
// bench's own seed, so the local minimum below is the one the bench ends in). The truth,
// simulated and scored against it, is the perfect model: the floor must lie within a factor
// 1.5 of its score (the floor's estimate has a relative standard deviation of about
// sqrt(2 / nu_floor) = 0.1 at nu_floor ~ 200, the truth's score one of sqrt(2 / nu) = 0.08:
// 1.5 is about 3 standard deviations of their ratio; the floor before, the halves' scatter
// plus a bound on the noise model's bias, was 0.0346 against 0.0122: 2.8 times). The bench's
// 6-parameter fit ends in a local minimum with two values 32 and 6.3 std off their truth
// (the end point written out below, as the bench gave it); it must be flagged (verdict not
// "reaches"), where the floor before called it "reaches".
TEST(Calibrate, the_noise_floor_is_what_the_truth_scores_and_flags_the_six_parameter_local_minimum) {
  pdrig::test::TempDir dir;
  const std::string sim = (dir / "truth-sim.h5").string(), measured = (dir / "measured.h5").string();
  run_command(pdrig_exe + " sim --quiet --config " + write(dir, "truth.json", bench_case(true)) + " --out " + sim +
              " > /dev/null");
  run_command(python + " " + make_measured + " " + sim + " " + measured + " --noise 0.02");
  const json t = score_without_fit(dir, measured, bench_case(true));
  const double truth_score = t["objective"]["initial"].get<double>(), floor = t["objective"]["noise_floor"].get<double>();
  EXPECT_GT(floor / truth_score, 1 / 1.5) << t.dump(1);
  EXPECT_LT(floor / truth_score, 1.5) << t.dump(1);
  EXPECT_EQ(t["verdict"], "reaches") << t.dump(1);
  EXPECT_EQ(t["objective"]["noise_model"], "estimated") << t.dump(1);  // the default (docs/calibrate.md)

  // Where the bench's 6-parameter fit ended on main at e432d73 (951 evaluations, objective
  // 0.02465 dB^2 against the old floor's 0.0346: "reaches"; the driven bearing 35 std and the
  // transmission error 2.7 std off their truth, both reported identifiable).
  json wrong = bench_case(false);
  json& g = wrong["gear_pair"];
  g["driver"]["bearing_stiffness_n_per_m"] = 799916718.2807992;
  g["mesh_damping_ratio"] = 0.03006624381567427;
  wrong["housing"]["driver"]["stiffness_n_per_m"][1] = 5288327765.015422;
  g["transmission_error"][0]["amplitude_um"] = 6.602924087947876;
  g["driven"]["bearing_stiffness_n_per_m"] = 1801756806.801836;
  wrong["damper"]["stiffness_scale"] = 0.0008972576370306353;
  const json w = score_without_fit(dir, measured, wrong);
  std::printf("truth %.4g, floor %.4g dB^2; the local minimum %.4g, ratio %.3g, threshold %.3g\n", truth_score, floor,
              w["objective"]["initial"].get<double>(), w["objective"]["ratio"].get<double>(),
              w["objective"]["threshold"].get<double>());
  EXPECT_NE(w["verdict"], "reaches") << w.dump(1);
  EXPECT_GT(w["objective"]["ratio"].get<double>(), w["objective"]["threshold"].get<double>()) << w.dump(1);
}

// Repeatable: the candidates of a batch are simulated over the threads in whatever order
// the scheduler gives, but each result goes to its candidate's slot and is scored in
// candidate order, so the fit is the same bit for bit with one thread, with two, and run
// again (a small budget: an 8-point design, two starts, one refinement step).
TEST(Calibrate, the_fit_is_the_same_whatever_the_threads_and_their_order) {
  pdrig::test::TempDir dir;
  json truth = short_case();
  truth["gear_pair"]["driver"]["bearing_stiffness_n_per_m"] = k_true;
  truth["gear_pair"]["mesh_damping_ratio"] = zeta_true;
  const std::string measured = measured_session(dir, truth);
  const std::string nominal = write(dir, "nominal.json", short_case());
  auto fit = [&](int jobs, const std::string& name) {
    return run_command(pdrig_exe + " calibrate --quiet --json " + measured + " --config " + nominal + " --out " +
                       (dir / name).string() + " --jobs " + std::to_string(jobs) + " --parameter " + k_key +
                       "=1e8:5e9 --parameter " + zeta_key +
                       "=0.01:0.2 --global-evaluations 8 --zoom-points 4 --starts 2 --local-evaluations 6 --refine-iterations 1 "
                       "--reruns 2");
  };
  const std::string two = fit(2, "a.json"), again = fit(2, "b.json"), one = fit(1, "c.json");
  EXPECT_EQ(two, again);
  EXPECT_EQ(two, one);
  EXPECT_GT(json::parse(two)["evaluations"].get<int>(), 8);
}

// Chaotic responses (docs/calibrate.md, "Chaotic responses"): the light-load case, the
// identifiability truth at 600 N m, where the teeth lose contact at mesh damping 0.03. No
// fit: the case's own values, the damping listed, its Jacobian, the optimum's 8 reruns
// (the load x (1 + 1e-9 k)) and the verdict. At the truth one rerun moves the objective by
// far more than the noise floor (1.9 to 5.7 dB^2 against 0.011 when this was written), so
// the objective must be called chaotic, judged by the reruns' mean against the floor plus
// the model's own scatter D (both recomputed here from the printed figures: the mean of the
// reruns, the largest departure, F_rep / (F_floor + D)), reach it, and give no std. With the
// damping 10 % higher the teeth stay in contact: the reruns move the objective by less than
// the floor (7e-6 dB^2), it is not chaotic, and the ordinary verdict says the fit does not
// reach the floor (27.7 dB^2, 2560 times it): the scatter in the floor does not pass a
// wrong value that is not chaotic.
TEST(Calibrate, a_chaotic_objective_is_judged_against_the_floor_plus_the_models_own_scatter_without_std) {
  pdrig::test::TempDir dir;
  json truth = short_case();
  truth["gear_pair"]["load_torque_n_m"] = 600;
  truth["gear_pair"]["driver"]["bearing_stiffness_n_per_m"] = k_true;
  truth["gear_pair"]["mesh_damping_ratio"] = zeta_true;
  truth["housing"]["driver"]["stiffness_n_per_m"][1] = housing_k_true;
  const std::string measured = measured_session(dir, truth);
  const std::string config = write(dir, "truth.json", truth);
  auto judge = [&](const std::string& extra) {
    return json::parse(run_command(pdrig_exe + " calibrate --quiet --json --jobs 1 " + measured + " --config " + config +
                                   " --out " + (dir / "c.json").string() + " --parameter " + zeta_key +
                                   "=0.01:0.2 --global-evaluations -1 --local-evaluations -1 --refine-iterations 0" +
                                   extra));
  };
  const json r = judge("");
  const json& o = r["objective"];
  ASSERT_TRUE(o["chaotic"].is_boolean()) << o.dump();
  EXPECT_TRUE(o["chaotic"].get<bool>()) << o.dump();
  ASSERT_EQ(o["reruns"].size(), 8u);
  double mean = 0, spread = 0;
  for (const json& f : o["reruns"]) {
    mean += f.get<double>() / 8;
    spread = std::max(spread, std::abs(f.get<double>() - o["final"].get<double>()));
  }
  const double floor = o["noise_floor"].get<double>(), d = o["model_scatter"].get<double>();
  EXPECT_GT(spread, floor);
  EXPECT_NEAR(o["rerun_spread"].get<double>(), spread, 1e-12 * spread);
  EXPECT_NEAR(o["repeat_mean"].get<double>(), mean, 1e-12 * mean);
  EXPECT_GT(d, 0);
  EXPECT_NEAR(o["floor_with_scatter"].get<double>(), floor + d, 1e-12 * (floor + d));
  EXPECT_NEAR(o["ratio"].get<double>(), mean / (floor + d), 1e-12 * mean / (floor + d));
  EXPECT_EQ(r["verdict"], "reaches") << r["verdict_text"];
  EXPECT_NE(r["verdict_text"].get<std::string>().find("chaotic"), std::string::npos);
  const json& p = r["parameters"][0];
  EXPECT_TRUE(p["std"].is_null());
  EXPECT_FALSE(p["identifiable"].get<bool>());
  EXPECT_NE(p["note"].get<std::string>().find("chaotic"), std::string::npos) << p["note"];

  const json w = judge(" --set " + zeta_key + "=0.033");
  EXPECT_FALSE(w["objective"]["chaotic"].get<bool>()) << w["objective"].dump();
  EXPECT_LT(w["objective"]["rerun_spread"].get<double>(), w["objective"]["noise_floor"].get<double>());
  EXPECT_EQ(w["verdict"], "does-not-reach");
}
