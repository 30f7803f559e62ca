// pdrig report SESSION --case CASE: the simulated side is made from exactly the points
// of the session's runs. Checked against pdrig sweep, an independent path to the same
// points (the simulator is deterministic: the gear integrator is, and the DEM is bitwise
// independent of its thread count): the report's merged simulated session holds the
// sweep's samples bit for bit, a point store pre-filled by the sweep is used as is (no
// point simulated again), every measured run with a known point gets an exact partner,
// and the run without a speed gets none.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "daq/emulated_session.hpp"
#include "daq/recording_reader.hpp"
#include "daq/recording_writer.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using pdrig::test::run_command;

const std::string pdrig_exe = PDRIG_BINARY;

/// The quick coupled case shortened to a few hundred coupling intervals.
std::string short_quick_case(const pdrig::test::TempDir& dir) {
  std::ifstream in(std::string(PDRIG_SOURCE_DIR) + "/config/sim/quick.json");
  json c = json::parse(in);
  c["output"]["duration_s"] = 0.04;
  c["output"]["warmup_revolutions"] = 0.05;
  const auto cfg = dir / "quick-short.json";
  std::ofstream(cfg) << c.dump(1);
  return cfg.string();
}

/// Samples of the run at (speed, fill) of a session, by label.
std::map<std::string, std::vector<float>> samples_by_label(const fs::path& file) {
  pdrig::daq::RecordingReader r(file);
  std::map<std::string, std::vector<float>> out;
  for (std::size_t i = 0; i < r.session().runs.size(); ++i) {
    const auto& info = r.session().runs[i];
    std::vector<float> v(static_cast<std::size_t>(info.sample_count) * 3);
    auto src = r.open_run(i);
    std::size_t got = 0;
    while (std::size_t n = src->read(std::span<float>(v).subspan(got * 3))) got += n;
    out[info.label] = std::move(v);
  }
  return out;
}

/// A measured session at 300 rpm, 0 and 88 %, from the bench emulator, plus a run with
/// no speed (the emulator's 0 % run again, its speed set to unknown).
fs::path measured_session(const pdrig::test::TempDir& dir) {
  pdrig::daq::EmulatedSessionSpec spec;
  spec.speeds_rpm = {300};
  spec.filling_rates = {0, 0.88};
  spec.run_duration_s = 0.3;
  const fs::path emu = dir / "emulated.h5";
  pdrig::daq::write_emulated_session(emu, spec);
  pdrig::daq::RecordingReader r(emu);
  pdrig::daq::SessionInfo s = r.session();
  const fs::path out = dir / "measured.h5";
  pdrig::daq::RecordingWriter w(out, s);
  const std::size_t si = w.add_sensor(s.sensors.at(0));
  auto runs = s.runs;
  runs.push_back(runs[0]);
  runs.back().label = "unknown-speed";
  runs.back().speed_rpm = pdrig::daq::unknown;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& src_run = s.runs[i % s.runs.size()];
    std::vector<float> v(static_cast<std::size_t>(src_run.sample_count) * s.sensors[0].axes.size());
    auto src = r.open_run(i % s.runs.size());
    std::size_t got = 0;
    while (std::size_t n = src->read(std::span<float>(v).subspan(got * s.sensors[0].axes.size()))) got += n;
    pdrig::daq::RunInfo run = runs[i];
    run.first_sample = w.frames(si);
    w.append(si, v);
    run.sample_count = w.frames(si) - run.first_sample;
    w.add_run(run);
  }
  w.commit();
  return out;
}

TEST(ReportCase, simulates_exactly_the_sessions_points_and_reuses_a_sweeps_point_store) {
  pdrig::test::TempDir dir;
  const std::string cfg = short_quick_case(dir);
  const fs::path session = measured_session(dir);
  // The independent path: a sweep of the same two points.
  const fs::path sweep = dir / "sweep.h5";
  int code = 0;
  std::string out = run_command(pdrig_exe + " sweep --config " + cfg + " --speed-rpm 300 --fill 0.88 --jobs 2 --quiet --out " +
                                    sweep.string() + " 2>&1", &code);
  ASSERT_EQ(code, 0) << out;
  const auto swept = samples_by_label(sweep);
  ASSERT_EQ(swept.size(), 2u);

  // Fresh: the report simulates both points itself, into OUT/points.
  const fs::path fresh = dir / "fresh";
  out = run_command(pdrig_exe + " report " + session.string() + " --case " + cfg + " --quiet --out " + fresh.string() +
                        " 2>&1", &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("2 point(s) for the session's runs, 0 already in"), std::string::npos) << out;
  EXPECT_NE(out.find("run unknown-speed has no speed or filling rate"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(fresh / "points" / "300rpm-0%.h5"));
  EXPECT_TRUE(fs::exists(fresh / "points" / "300rpm-88%.h5"));
  EXPECT_EQ(samples_by_label(fresh / "simulated.h5"), swept);

  // Pre-filled store: nothing simulated, same simulated session.
  const fs::path reused = dir / "reused";
  out = run_command(pdrig_exe + " report " + session.string() + " --case " + cfg + " --points-dir " + sweep.string() +
                        ".points --quiet --out " + reused.string() + " 2>&1", &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("2 point(s) for the session's runs, 2 already in"), std::string::npos) << out;
  EXPECT_NE(out.find("0 to simulate"), std::string::npos) << out;
  EXPECT_EQ(samples_by_label(reused / "simulated.h5"), swept);

  std::ifstream rj(reused / "report.json");
  const json report = json::parse(rj);
  const auto& pairs = report["comparison"]["pairs"];
  ASSERT_EQ(pairs.size(), 2u) << pairs.dump();
  std::set<std::string> measured;
  for (const auto& p : pairs) {
    EXPECT_EQ(p["match"], "exact") << p.dump();
    measured.insert(p["measured_run"].get<std::string>());
  }
  EXPECT_EQ(measured.count("unknown-speed"), 0u);
  EXPECT_EQ(report["comparison"]["unpaired_measured_runs"], json::array({"unknown-speed"}));
  // The report's page carries the simulated curves.
  std::ifstream html_in(reused / "report.html");
  const std::string html((std::istreambuf_iterator<char>(html_in)), {});
  EXPECT_NE(html.find("simulated 0 %"), std::string::npos);

  // --sim and --case together are refused.
  out = run_command(pdrig_exe + " report " + session.string() + " --case " + cfg + " --sim " + sweep.string() +
                        " --out " + (dir / "x").string() + " 2>&1", &code);
  EXPECT_NE(code, 0);
  EXPECT_NE(out.find("--sim and --case"), std::string::npos) << out;
}

}  // namespace
