// `pdrig sim` on the gear-only baseline case: the simulated session reads back as a
// session (source = simulated) whose spectra carry the mesh harmonics the case
// excites, and bad cases fail naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "config/value_text.hpp"
#include "daq/recording_reader.hpp"
#include "tests/support/temp_dir.hpp"

using nlohmann::json;
using pdrig::test::run_command;

namespace {
const std::string pdrig_exe = PDRIG_BINARY;
const std::string case_file = std::string(PDRIG_SOURCE_DIR) + "/config/sim/gear-baseline.json";
}  // namespace

TEST(SimCli, gear_baseline_writes_a_simulated_session_with_mesh_harmonics) {
  pdrig::test::TempDir dir;
  const std::string out = (dir / "sim.h5").string();
  run_command(pdrig_exe + " sim --quiet --config " + case_file + " --speed-rpm 300,600 --out " + out);
  pdrig::daq::RecordingReader r(out);
  EXPECT_EQ(r.session().source, "simulated");
  // Two sensors (docs/sim-case.md, "Sensors"): per point a bearing-cap run, then a
  // gear-centre run; each sensor with its location.
  ASSERT_EQ(r.session().runs.size(), 4u);
  ASSERT_EQ(r.session().sensors.size(), 2u);
  EXPECT_EQ(r.session().sensors[0].id, "sim-bearing-cap");
  EXPECT_EQ(r.session().sensors[1].id, "sim-gear-centre");
  EXPECT_NE(r.session().sensors[0].location.find("bearing cap"), std::string::npos);
  EXPECT_NE(r.session().sensors[1].location.find("centre"), std::string::npos);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.session().runs[i].sensor_id, i < 2 ? "sim-bearing-cap" : "sim-gear-centre");
  EXPECT_EQ(r.session().rig.driver_teeth, 30);
  json a = json::parse(run_command(pdrig_exe + " analyze --json --quiet " + out));
  // The table takes the bearing-cap runs only: one value per point, no averaging of sensors.
  EXPECT_EQ(a["table_sensor"], "sim-bearing-cap");
  ASSERT_EQ(a["runs"].size(), 4u);
  for (std::size_t run_index = 0; run_index < 4; ++run_index) {
    const json& run = a["runs"][run_index];
    // The transmission error excites orders 1-3 of the mesh frequency (z1 n / 60): the
    // axis along the line of action (gear centre: y; bearing cap as mounted: x) must show
    // peaks labelled as mesh harmonics, at their frequency within one bin. Every axis of
    // the bearing cap is non-zero (z from the misalignment's axial and tilting loads).
    const bool cap = run["sensor_id"] == "sim-bearing-cap";
    const double fm = 30 * run["speed_rpm"].get<double>() / 60;
    EXPECT_NEAR(run["gear"]["mesh_hz"].get<double>(), fm, 1e-9);
    if (cap) {
      for (int ax = 0; ax < 3; ++ax) EXPECT_GT(run["axes"][ax]["rms"].get<double>(), 1e-4) << run["label"] << " axis " << ax;
    }
    int mesh_peaks = 0;
    std::vector<double> amplitude;
    std::string lines;
    for (const json& p : run["axes"][cap ? 0 : 1]["peaks"])
      if (p["line"].is_string() && p["line"].get<std::string>().find("GMF") != std::string::npos &&
          p["line"].get<std::string>().find("f") == std::string::npos) {
        ++mesh_peaks;
        EXPECT_NEAR(p["frequency_hz"].get<double>(), p["line_frequency_hz"].get<double>(),
                    run["welch"]["resolution_hz"].get<double>());
        amplitude.push_back(p["amplitude"].get<double>());
        lines += " " + pdrig::config::value_text(p["line_frequency_hz"].get<double>());
      }
    // Each mesh line's amplitude against an independent estimate from the recorded samples:
    // h5py + a least-squares fit of a cosine and a sine at the line's frequency over the
    // whole run (line_amplitudes.py: no window, no bins). The response is periodic, so both
    // are the line's true amplitude: they agree to 1.1e-4 here; 1e-3 allows the leakage of
    // the lines not fitted (at most 1 / (pi df T) = 1.7e-3 of a line df = 150 Hz away over
    // T = 1.28 s, from weaker or equal lines) and fails on a scaling error of the peak
    // amplitude (the window correction, a unit) or on a line the spectrum shows but the
    // samples do not hold.
    if (!amplitude.empty()) {
      const json fit = json::parse(run_command(std::string(PDRIG_PYTHON) + " " + PDRIG_SOURCE_DIR +
                                               "/tests/verification/sim/line_amplitudes.py " + out + " " +
                                               std::to_string(run_index) + " " + (cap ? "0" : "1") + lines));
      ASSERT_EQ(fit["amplitudes"].size(), amplitude.size());
      for (std::size_t k = 0; k < amplitude.size(); ++k)
        EXPECT_NEAR(amplitude[k] / fit["amplitudes"][k].get<double>(), 1.0, 1e-3)
            << run["label"] << " " << run["sensor_id"] << " line " << k;
    }
    // The bearing cap's strongest lines are the high mesh harmonics (11-13x at 300 rpm) that
    // its housing's 1.6 kHz resonance amplifies; at least one of orders 1-3 is among them.
    EXPECT_GE(mesh_peaks, cap ? 1 : 2) << run["label"] << " " << run["sensor_id"];
  }
}

TEST(SimCli, particles_without_coupling_and_bad_keys_are_refused) {
  pdrig::test::TempDir dir;
  int code = 0;
  std::string msg = run_command(pdrig_exe + " sim --config " + case_file + " --fill 88% --out " +
                                    (dir / "x.h5").string() + " 2>&1", &code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(msg.find("coupling"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.h5"));

  std::ifstream in(case_file);
  json c = json::parse(in);
  c["gear_pair"]["driver"]["mass_kg"] = -1;
  const auto bad = dir / "bad.json";
  std::ofstream(bad) << c.dump();
  msg = run_command(pdrig_exe + " sim --config " + bad.string() + " --out " + (dir / "y.h5").string() + " 2>&1", &code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(msg.find("gear_pair.driver.mass_kg = -1: must be > 0"), std::string::npos) << msg;
}

// The coupled case with particles, shortened: the DEM damper is built as the case says
// and its figures land in /simulation. N_full = round(0.62 V_slice / V_particle) with
// V_slice = pi 0.035^2 0.0058 m^3 and V_particle = 4/3 pi 0.001^3 m^3; N = round(0.88 N_full);
// load scale = 0.13 / 0.0058. The damper must dissipate energy (e < 1, friction).
TEST(SimCli, quick_case_with_particles_records_the_damper) {
  pdrig::test::TempDir dir;
  std::ifstream in(std::string(PDRIG_SOURCE_DIR) + "/config/sim/quick.json");
  json c = json::parse(in);
  c["output"]["duration_s"] = 0.02;
  c["output"]["warmup_revolutions"] = 0.1;
  const auto cfg = dir / "quick-short.json";
  std::ofstream(cfg) << c.dump();
  const std::string out = (dir / "q.h5").string();
  run_command(pdrig_exe + " sim --quiet --config " + cfg.string() + " --fill 0.88 --out " + out);
  const std::string probe = std::string(PDRIG_PYTHON) +
                            " -c \"import h5py,json; a=dict(h5py.File('" + out +
                            "')['simulation/run_0000'].attrs); print(json.dumps({k: float(v) for k, v in a.items()}))\"";
  json a = json::parse(run_command(probe));
  const double n_full = std::round(0.62 * M_PI * 0.035 * 0.035 * 0.0058 / (4.0 / 3.0 * M_PI * 1e-9));
  EXPECT_EQ(a["n_full"].get<double>(), n_full);
  EXPECT_EQ(a["particles"].get<double>(), std::round(0.88 * n_full));
  EXPECT_NEAR(a["load_scale"].get<double>(), 0.13 / 0.0058, 1e-9);
  EXPECT_DOUBLE_EQ(a["stiffness_scale"].get<double>(), 0.001);
  EXPECT_GT(a["dissipated_j"].get<double>(), 0.0);
  // Gamma by component (docs/sim-case.md): the field at the cavity axis, 0.10 m, at 300 rpm
  // less gravity, (10 pi)^2 0.1 - 9.81 m/s^2; the case's tungsten-aluminium friction 0.3;
  // rigid walls on a lumped gear that does not move axially: no axial wall acceleration.
  EXPECT_NEAR(a["gamma_radius_m"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(a["gamma_field_m_per_s2"].get<double>(), 100 * M_PI * M_PI * 0.1 - 9.81, 1e-9);
  EXPECT_DOUBLE_EQ(a["gamma_gravity_m_per_s2"].get<double>(), 9.81);
  EXPECT_DOUBLE_EQ(a["gamma_friction"].get<double>(), 0.3);
  EXPECT_GT(a["gamma_radial_rms"].get<double>(), 0.0);
  EXPECT_GE(a["gamma_radial_peak"].get<double>(), a["gamma_radial_rms"].get<double>());
  EXPECT_GT(a["gamma_tangential_rms"].get<double>(), 0.0);
  EXPECT_EQ(a["gamma_axial_rms"].get<double>(), 0.0);
  pdrig::daq::RecordingReader r(out);
  ASSERT_EQ(r.session().runs.size(), 2u);  // bearing cap, gear centre
  EXPECT_DOUBLE_EQ(r.session().runs[0].filling_rate, 0.88);
  EXPECT_EQ(r.session().runs[0].sample_count, 128);  // 0.02 s at 6400 Hz
}

// coupling.frozen_bed (docs/sim-case.md): the bed settles through the warm-up, then is glued.
// A glued bed has no contacts that work: the run books no dissipation and its gear-fixed
// energy terms stay constant (frame residual exactly 0); its point line says FROZEN and the
// run's attribute frozen_bed is 1. Without a warm-up there is no settled bed to glue: refused,
// naming the key.
TEST(SimCli, a_frozen_bed_run_dissipates_nothing_and_says_so) {
  pdrig::test::TempDir dir;
  std::ifstream in(std::string(PDRIG_SOURCE_DIR) + "/config/sim/quick.json");
  json c = json::parse(in);
  c["output"]["duration_s"] = 0.02;
  c["output"]["warmup_revolutions"] = 0.1;
  c["output"]["energy_balance"] = true;
  c["coupling"]["frozen_bed"] = true;
  const auto cfg = dir / "quick-frozen.json";
  std::ofstream(cfg) << c.dump();
  const std::string out = (dir / "f.h5").string();
  const std::string log = run_command(pdrig_exe + " sim --config " + cfg.string() + " --fill 0.88 --out " + out + " 2>&1");
  EXPECT_NE(log.find("bed FROZEN"), std::string::npos) << log;
  const std::string probe = std::string(PDRIG_PYTHON) +
                            " -c \"import h5py,json; a=dict(h5py.File('" + out +
                            "')['simulation/run_0000'].attrs); print(json.dumps({k: float(v) for k, v in a.items()}))\"";
  json a = json::parse(run_command(probe));
  EXPECT_EQ(a["frozen_bed"].get<double>(), 1.0);
  EXPECT_EQ(a["dissipated_j"].get<double>(), 0.0);
  EXPECT_EQ(a["energy_frame_residual_j"].get<double>(), 0.0);
  EXPECT_EQ(a["energy_frame_kinetic_change_j"].get<double>(), 0.0);
  EXPECT_GT(std::abs(a["energy_walls_work_j"].get<double>()), 0.0);

  c["output"]["warmup_revolutions"] = 0;
  std::ofstream(cfg) << c.dump();
  int code = 0;
  const std::string msg =
      run_command(pdrig_exe + " sim --config " + cfg.string() + " --fill 0.88 --out " + (dir / "g.h5").string() + " 2>&1", &code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(msg.find("coupling.frozen_bed = true: needs output.warmup_revolutions > 0"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(dir / "g.h5"));
}

// The finite-element driver body in the loop, one way (docs/flexible-body.md): the body
// follows the hub and carries the loads, so the recorded gear-centre response must be
// the same, sample for sample, as without it, while the body's figures are recorded:
// the elastic cavity-wall displacement of a steel gear under a ~1e4 N mesh force is of
// the order of micrometres (it is 1-2 um for the 12 mm Tet10 mesh), nowhere near a
// particle radius (1 mm).
TEST(SimCli, flexible_body_one_way_leaves_the_gear_response_and_records_the_body) {
  pdrig::test::TempDir dir;
  std::ifstream in(std::string(PDRIG_SOURCE_DIR) + "/config/sim/quick.json");
  json c = json::parse(in);
  c["output"]["duration_s"] = 0.005;
  c["output"]["warmup_revolutions"] = 0.02;
  const auto rigid_cfg = dir / "rigid.json", flex_cfg = dir / "flexible.json";
  std::ofstream(rigid_cfg) << c.dump();
  std::ifstream gin(std::string(PDRIG_SOURCE_DIR) + "/config/fem/paper-gear.json");
  json gear = json::parse(gin);
  gear["mesh"] = {{"size_m", 0.03}, {"element", "tet4"}};  // coarse: the test is about the loop, not the modes
  c["flexible_body"] = {{"gear", gear},
                        {"material", {{"youngs_modulus_pa", 2.1e11}, {"poisson_ratio", 0.3}, {"density_kg_per_m3", 7850}}},
                        {"modes", 6},
                        {"damping_ratio", 0.02},
                        {"sensor_point_m", {0, 0.15, 0.065}},
                        {"coupling", "one_way"},  // two-way changes the response
                        {"elastic_walls", "none"}};  // so do walls that follow the body
  std::ofstream(flex_cfg) << c.dump();
  const std::string rigid = (dir / "r.h5").string(), flex = (dir / "f.h5").string();
  run_command(pdrig_exe + " sim --quiet --config " + rigid_cfg.string() + " --fill 0.5 --out " + rigid);
  const std::string log = run_command(pdrig_exe + " sim --config " + flex_cfg.string() + " --fill 0.5 --out " + flex);
  EXPECT_NE(log.find("flexible body:"), std::string::npos) << log;
  auto samples = [](const std::string& file) {
    pdrig::daq::RecordingReader r(file);
    std::vector<float> v(r.session().runs.at(0).sample_count * 3);
    auto src = r.open_run(0);
    std::size_t got = 0;
    while (std::size_t n = src->read(std::span<float>(v).subspan(got * 3))) got += n;
    return v;
  };
  EXPECT_EQ(samples(rigid), samples(flex));
  const std::string probe = std::string(PDRIG_PYTHON) + " -c \"import h5py,json; a=dict(h5py.File('" + flex +
                            "')['simulation/run_0000'].attrs); print(json.dumps({k: float(v) for k, v in a.items() "
                            "if k != 'model'}))\"";
  json a = json::parse(run_command(probe));
  ASSERT_TRUE(a.contains("cavity_displacement_peak_m")) << a.dump();
  EXPECT_GT(a["cavity_displacement_peak_m"].get<double>(), 1e-8);
  EXPECT_LT(a["cavity_displacement_peak_m"].get<double>(), 1e-4);
  EXPECT_GT(a["wall_time_flexible_s"].get<double>(), 0.0);
  // Walls off: nothing followed, all of the displacement unfollowed.
  EXPECT_EQ(a["cavity_followed_peak_m"].get<double>(), 0.0);
  EXPECT_EQ(a["cavity_unfollowed_peak_m"].get<double>(), a["cavity_displacement_peak_m"].get<double>());
}

// The lumped driver is the hub's rigid mass M_rr in the loop with an FE body; the body holds
// the meshed blank only, so `pdrig sim` compares M_rr with the body's rigid mass plus the
// case's flexible_body.hub_attachment (docs/flexible-body.md, Coupling). The demo's fit case
// states 72.2 kg = the blank + 18.66 kg of attachment. Closed form of the blank
// (config/fem/paper-gear.json): rho pi b (R^2 - r_bore^2 - 4 r_hole^2) with R = 0.15 m,
// r_bore = 0.03 m, r_hole = 0.035 m, b = 0.13 m, rho = 7850 kg/m^3: 53.54 kg. On the coarse
// 30 mm Tet4 mesh used here (the test is about the check, not the modes) the bore, the holes
// and the rim are polygons of a few segments inscribed in their circles: the holes lose
// area (the body gains mass), the rim loses mass. Measured 54.56 kg (+1.9 %); allowed 3 %,
// which still tells the blank from the 72.2 kg driver (+35 %) by a factor of ten.
TEST(SimCli, the_lumped_driver_is_checked_against_the_fe_body_with_its_hub_attachment) {
  pdrig::test::TempDir dir;
  std::ifstream in(std::string(PDRIG_SOURCE_DIR) + "/config/sim/demo-fit.json");
  json c = json::parse(in);
  c["output"]["duration_s"] = 0.005;
  c["output"]["warmup_revolutions"] = 0.03;  // the anti-alias filter needs 4.8 ms
  c["flexible_body"]["gear"]["mesh"] = {{"size_m", 0.03}, {"element", "tet4"}};
  c["flexible_body"]["modes"] = 4;
  const auto cfg = dir / "fit.json";
  std::ofstream(cfg) << c.dump();
  const std::string with = (dir / "with.h5").string();
  const std::string log = run_command(pdrig_exe + " sim --config " + cfg.string() + " --speed-rpm 300 --fill 0 --out " + with + " 2>&1");
  EXPECT_EQ(log.find("warning: the lumped driver"), std::string::npos) << log;
  const std::string probe = std::string(PDRIG_PYTHON) + " -c \"import h5py,json; a=dict(h5py.File('" + with +
                            "')['simulation/run_0000'].attrs); print(json.dumps({k: float(v) for k, v in a.items() "
                            "if k != 'model'}))\"";
  const json a = json::parse(run_command(probe));
  const double blank_kg = 7850 * M_PI * 0.13 * (0.15 * 0.15 - 0.03 * 0.03 - 4 * 0.035 * 0.035);
  EXPECT_NEAR(a["body_mass_kg"].get<double>(), blank_kg, 0.03 * blank_kg);
  EXPECT_EQ(a["hub_attachment_mass_kg"].get<double>(), c["flexible_body"]["hub_attachment"]["mass_kg"].get<double>());
  EXPECT_EQ(a["hub_attachment_inertia_kg_m2"].get<double>(),
            c["flexible_body"]["hub_attachment"]["inertia_kg_m2"].get<double>());
  // Without the attachment the 72.2 kg driver is 35 % heavier than the blank: warned, naming both.
  const std::string without = run_command(pdrig_exe + " sim --config " + cfg.string() +
                                          " --set flexible_body.hub_attachment=null --speed-rpm 300 --fill 0 --out " +
                                          (dir / "without.h5").string() + " 2>&1");
  EXPECT_NE(without.find("warning: the lumped driver (gear_pair.driver: 72.2 kg, 0.812 kg m^2) differs by more than 5 %"),
            std::string::npos) << without;
  EXPECT_NE(without.find("hub attachment (flexible_body.hub_attachment: 0 kg"), std::string::npos) << without;
  // A negative attachment is refused, naming the key.
  int rc = 0;
  const std::string bad = run_command(pdrig_exe + " sim --config " + cfg.string() +
                                          " --set flexible_body.hub_attachment.mass_kg=-1 --speed-rpm 300 --fill 0 --out " +
                                          (dir / "bad.h5").string() + " 2>&1", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(bad.find("hub_attachment.mass_kg"), std::string::npos) << bad;
}
