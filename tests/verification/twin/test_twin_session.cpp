// The twin-experiment sample session recordings/twin-session.h5 (recordings/README.md):
// what it claims to be, and the workflow run against the truth it records.
//
// Truth: the session's root attributes true.<key path>, read here with h5py (an outside
// reader), which scripts/twin_sensor_model.py copied from config/sim/twin-rig.json.
//
// Calibration: `pdrig calibrate` of the demo's fit case (config/sim/demo-fit.json: the quick
// case's gear pair with the FE driver on a coarser mesh than the twin's, the sensor's
// anti-alias filter, its mounting resonance through --sensor-response; scripts/demo.sh) on
// the session's 300 rpm no-particle run must reach the measurement's noise floor (the JSON
// verdict of docs/calibrate.md) and, for every parameter it reports a std for, put the truth
// within two std of the fitted value (a 95 % interval for a Gaussian estimate). A parameter
// flagged not identifiable or at a bound makes no claim. A subset, to keep the test short:
// one speed, three of the eight parameters the twin changes fitted from the nominal values,
// the other five set to their true values (known here, to test the fit of these three
// alone), as the demo's default does; MODE=staged bash scripts/demo.sh fits all eight from
// the nominal values in two stages on 300 and 600 rpm. Cost: about 60 evaluations of one
// FE run (about 1.2 s of CPU each on a quiet core).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.hpp"

using nlohmann::json;
using pdrig::test::run_command;

namespace {

const std::string pdrig_exe = PDRIG_BINARY;
const std::string source_dir = PDRIG_SOURCE_DIR;
const std::string python = PDRIG_PYTHON;
const std::string session = source_dir + "/recordings/twin-session.h5";

/// Root attributes of the session as JSON, read with h5py.
json root_attributes() {
  const std::string py = python + " -c \"import h5py, json, sys; f = h5py.File(sys.argv[1]); "
                                  "print(json.dumps({k: (v.decode() if isinstance(v, bytes) else "
                                  "v.item() if hasattr(v, 'item') else v) for k, v in f.attrs.items()}))\" " +
                         session;
  return json::parse(run_command(py));
}

}  // namespace

TEST(TwinSession, says_it_is_synthetic_and_records_its_truth_and_reduced_stiffness) {
  const json a = root_attributes();
  EXPECT_EQ(a["synthetic"], 1);
  EXPECT_NE(a["description"].get<std::string>().find("SYNTHETIC"), std::string::npos);
  EXPECT_NE(a["description"].get<std::string>().find("REDUCED stiffness"), std::string::npos);
  // The true values of config/sim/twin-rig.json (recordings/README.md's table).
  EXPECT_DOUBLE_EQ(a["true.gear_pair.driver.bearing_stiffness_n_per_m"].get<double>(), 1.2e9);
  EXPECT_DOUBLE_EQ(a["true.gear_pair.mesh_damping_ratio"].get<double>(), 0.08);
  EXPECT_DOUBLE_EQ(a["true.gear_pair.transmission_error.0.amplitude_um"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(a["true.gear_pair.transmission_error.1.amplitude_um"].get<double>(), 3.5);
  EXPECT_DOUBLE_EQ(a["true.housing.driver.stiffness_n_per_m.1"].get<double>(), 3e9);
  EXPECT_DOUBLE_EQ(a["true.damper.stiffness_scale"].get<double>(), 1e-3);
}

TEST(TwinSession, calibrate_of_the_demo_fit_case_reaches_the_floor_and_recovers_the_truth_within_two_std) {
  pdrig::test::TempDir dir;
  const json truth = root_attributes();
  auto truth_of = [&](const std::string& key) { return truth["true." + key].get<double>(); };
  // Known: set to the truth. Fitted: from the case's nominal values within these bounds.
  const std::vector<std::string> known{"gear_pair.driver.bearing_stiffness_n_per_m",
                                       "gear_pair.transmission_error.2.amplitude_um",
                                       "housing.driver.stiffness_n_per_m.0", "housing.driver.stiffness_n_per_m.1",
                                       "housing.driver.stiffness_n_per_m.2"};
  std::string cmd = pdrig_exe + " calibrate " + session + " --config " + source_dir +
                    "/config/sim/demo-fit.json --set calibration=null"
                    " --parameter gear_pair.mesh_damping_ratio=0.03:0.2"
                    " --parameter gear_pair.transmission_error.0.amplitude_um=0.5:20"
                    " --parameter gear_pair.transmission_error.1.amplitude_um=0.2:10"
                    " --sensor-response " + source_dir + "/config/sensor/twin-mounting.csv"
                    " --speed-rpm 300 --band 10:2500 --dynamic-range-db 30 --global-evaluations -1 --starts 1"
                    " --local-evaluations 30 --refine-iterations 6 --jobs 2 --quiet --json --out " +
                    (dir / "calibrated.json").string();
  for (const auto& k : known) {
    char v[64];
    std::snprintf(v, sizeof v, "%.17g", truth_of(k));
    cmd += " --set " + k + "=" + v;
  }
  int rc = -1;
  const std::string out = run_command(cmd + " 2>" + (dir / "stderr.txt").string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  const json r = json::parse(out);
  ASSERT_TRUE(r.contains("verdict"));
  EXPECT_EQ(r["verdict"], "reaches") << r["verdict_text"];
  int claims = 0;
  for (const auto& p : r["parameters"]) {
    const std::string key = p["key"];
    ASSERT_TRUE(truth.contains("true." + key)) << key;
    const double t = truth_of(key), fitted = p["fitted"].get<double>();
    std::cout << key << ": fitted " << fitted << ", true " << t << ", std "
              << (p["std"].is_null() ? std::string("none") : std::to_string(p["std"].get<double>())) << "\n";
    if (p["std"].is_null() || !p["identifiable"].get<bool>() || !p["at_bound"].is_null()) continue;  // no claim
    const double std = p["std"].get<double>();
    ++claims;
    EXPECT_LE(std::abs(fitted - t), 2 * std) << key << ": fitted " << fitted << " +- " << std << ", true " << t
                                             << " (" << (fitted - t) / std << " std)";
  }
  EXPECT_EQ(claims, 3) << "each of the three fitted parameters should be identified";
  std::cout << "verdict: " << r["verdict_text"].get<std::string>() << "; " << claims << " parameter(s) with a std\n";
}
