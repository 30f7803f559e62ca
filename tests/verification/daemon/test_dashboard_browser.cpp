// The dashboard in a real browser (Debian's headless chromium over the DevTools
// protocol) while a replay streams into the daemon: live numbers appear and change
// (by server-sent events, and by polling when the browser lacks EventSource),
// and starting and stopping a run from the page creates the run with the form's
// values; its report link opens the report of the session with that run. Checked
// against the daemon's status API and the values typed, not against the page itself.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "tests/support/temp_dir.hpp"
#include "tests/verification/daemon/daemon_harness.hpp"
#include "tests/support/optional_data.hpp"

using pdrig::test::Daemon;
using pdrig::test::TempDir;
namespace fs = std::filesystem;

namespace {
/// The text of a file ("" when there is none): the driver's stderr, for a failure message.
std::string text_of(const fs::path& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// config/sim/quick.json.
nlohmann::json quick_case() {
  std::ifstream in(std::string(PDRIG_SOURCE_DIR) + "/config/sim/quick.json");
  return nlohmann::json::parse(in);
}

/// Writes case `c` as dir/`name` and dir/rig.json, the test daemon's config with a live twin
/// of that case simulating `jobs` points at once.
void write_twin_config(const TempDir& dir, const nlohmann::json& c, const std::string& name, int jobs) {
  std::ofstream(dir / name) << c.dump(1);
  nlohmann::json cfg = nlohmann::json::parse(pdrig::test::daemon_config(dir / "rec"));
  cfg["simulation"] = {{"case", name}, {"jobs", jobs}, {"cache_folder", "cache"}};
  std::ofstream(dir / "rig.json") << cfg.dump(2);
}

/// Runs the DevTools driver `script` (this folder) on `url` with a fresh chromium profile in
/// `dir` and the extra arguments `args`: its stdout; its exit status in `code`, its stderr in
/// dir/driver-stderr.txt.
std::string run_driver(const std::string& script, const std::string& url, const TempDir& dir, int& code,
                       const std::string& args = "") {
  return pdrig::test::run_command("node --experimental-websocket " + std::string(PDRIG_SOURCE_DIR) +
                                      "/tests/verification/daemon/" + script + " " + url + " " +
                                      (dir / "chromium-profile").string() + args + " 2>" +
                                      (dir / "driver-stderr.txt").string(),
                                  &code);
}
}  // namespace

TEST(DashboardBrowser, shows_live_numbers_and_starts_a_run_from_the_page) {
  PDRIG_SKIP_UNLESS_PROGRAM("/usr/bin/chromium", "the headless browser that loads the dashboard");
  TempDir dir;
  std::ofstream(dir / "rig.json") << pdrig::test::daemon_config(dir / "rec");
  Daemon d(dir.path(), dir / "rig.json");
  ASSERT_TRUE(d.running()) << d.log();
  const std::string replay = std::string("exec ") + PDRIG_BINARY + " replay " + PDRIG_SOURCE_DIR +
                             "/tests/fixtures/emulator-session.h5 --to 127.0.0.1:" +
                             std::to_string(d.port("binary_tcp_port")) + " --speed 1 --no-runs --quiet";
  pid_t rp = pdrig::test::spawn_shell(replay);
  ASSERT_GT(rp, 0);
  const std::string url = "http://127.0.0.1:" + std::to_string(d.port("http_port")) + "/";
  int code = 0;
  const std::string out = run_driver("dashboard_cdp.mjs", url, dir, code);
  kill(rp, SIGKILL);
  waitpid(rp, nullptr, 0);
  ASSERT_EQ(code, 0) << out << "\ndriver's stderr: " << text_of(dir / "driver-stderr.txt");
  const auto seen = nlohmann::json::parse(out);
  EXPECT_TRUE(seen["ok"].get<bool>());
  EXPECT_GT(seen["frames2"].get<double>(), seen["frames1"].get<double>());
  EXPECT_EQ(seen["trace_lines"].get<int>(), 3);  // x, y, z in the dygraph
  // Live data came by server-sent events; without EventSource the page polls instead.
  EXPECT_EQ(seen["transport"], "live: server-sent events") << seen.dump();
  EXPECT_FALSE(seen["poll_has_event_source"].get<bool>());
  EXPECT_EQ(seen["poll_transport"], "live: polling") << seen.dump();
  EXPECT_GT(seen["poll_frames2"].get<double>(), seen["poll_frames1"].get<double>()) << seen.dump();
  const auto st = d.status();
  ASSERT_EQ(st["runs"].size(), 1u) << st.dump();
  const auto& run = st["runs"][0];
  EXPECT_EQ(run["label"], "browser-run");
  EXPECT_EQ(run["speed_rpm"], 450.0);
  EXPECT_DOUBLE_EQ(run["filling_rate"].get<double>(), 0.87);
  EXPECT_EQ(run["particle_material"], "tungsten");
  EXPECT_DOUBLE_EQ(run["particle_diameter_m"].get<double>(), 0.002);
  EXPECT_FALSE(run["open"].get<bool>());
  EXPECT_GT(run["sample_count"].get<int>(), 0);
  // The dashboard's report link leads to the report of the session being recorded,
  // which holds the run made from the page: 450 rpm, so one spectra and one RMS figure.
  const std::string name = std::filesystem::path(d.session_file()).filename().string();
  EXPECT_EQ(seen["report_href"], "/report?session=" + name);
  EXPECT_EQ(seen["report_url"], url + "report?session=" + name);
  EXPECT_NE(seen["report_title"].get<std::string>().find(name), std::string::npos) << seen.dump();
  EXPECT_EQ(seen["report_figures"], nlohmann::json({"fig-spectra-450rpm-particles", "fig-rms-450rpm"})) << seen.dump();
  EXPECT_EQ(d.stop(), 0);
}

// The dashboard of a daemon with the live twin (the quick case, shortened): while a run
// is open at a simulated point, the PSD plot shows the simulated PSD (solid red) over
// the measured one (dashed blue) on labelled log axes, with the legend; the RMS table,
// the simulation queue and the study table show the twin's numbers. The screenshot is
// checked for the overlay's pixels inside the PSD plot, and the page's numbers against
// the daemon's API (/api/sim/point, /api/sim), not against the page itself.
TEST(DashboardBrowser, overlays_the_simulated_psd_of_the_open_runs_point) {
  PDRIG_SKIP_UNLESS_PROGRAM("/usr/bin/chromium", "the headless browser that loads the dashboard");
  TempDir dir;
  nlohmann::json c = quick_case();
  c["output"]["duration_s"] = 0.16;
  c["output"]["warmup_revolutions"] = 0.05;
  write_twin_config(dir, c, "quick-short.json", 2);
  Daemon d(dir.path(), dir / "rig.json");
  ASSERT_TRUE(d.running()) << d.log();
  ASSERT_EQ(d.http("POST", "/api/sim/points",
                   R"({"points": [{"speed_rpm": 300, "filling_rate": 0}, {"speed_rpm": 300, "filling_rate": 0.88}]})").status,
            200);
  for (int i = 0; i < 6000; ++i) {
    int done = 0;
    const auto sim = d.http("GET", "/api/sim").json();
    for (const auto& p : sim["points"]) done += p["state"] == "done" && p["analysed"] == true;
    if (done == 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const auto point = d.http("GET", "/api/sim/point?speed_rpm=300&filling_rate=0.88");
  ASSERT_EQ(point.status, 200) << point.body << d.log();
  const std::string replay = std::string("exec ") + PDRIG_BINARY + " replay " + PDRIG_SOURCE_DIR +
                             "/tests/fixtures/emulator-session.h5 --to 127.0.0.1:" +
                             std::to_string(d.port("binary_tcp_port")) + " --speed 1 --no-runs --quiet";
  pid_t rp = pdrig::test::spawn_shell(replay);
  ASSERT_GT(rp, 0);
  // A finished run at 0 % of at least 1 s of frames (for the study's measured cells),
  // then the open run at 88 %; frames counted by the daemon, whatever the replay's pace.
  ASSERT_TRUE(d.wait_recorded(1)) << d.log();
  ASSERT_EQ(d.http("POST", "/api/runs/start", R"({"label": "r0", "speed_rpm": 300, "filling_rate": 0})").status, 200);
  const auto r0_start = d.status()["sensors"][0]["frames_recorded"].get<std::uint64_t>();
  ASSERT_TRUE(d.wait_recorded(r0_start + 8000)) << d.log();
  ASSERT_EQ(d.http("POST", "/api/runs/start", R"({"label": "r88", "speed_rpm": 300, "filling_rate": 0.88})").status, 200);
  const std::string url = "http://127.0.0.1:" + std::to_string(d.port("http_port")) + "/";
  const fs::path png = dir / "dashboard.png";
  int code = 0;
  const std::string out = run_driver("dashboard_twin_cdp.mjs", url, dir, code, " " + png.string());
  kill(rp, SIGKILL);
  waitpid(rp, nullptr, 0);
  ASSERT_EQ(code, 0) << out << "\ndriver's stderr: " << text_of(dir / "driver-stderr.txt");
  const auto seen = nlohmann::json::parse(out);
  EXPECT_EQ(seen["labels"], nlohmann::json({"frequency [Hz]", "measured", "simulated"}));
  EXPECT_NE(seen["legend"].get<std::string>().find("simulated"), std::string::npos) << seen.dump();
  EXPECT_NE(seen["legend"].get<std::string>().find("measured"), std::string::npos) << seen.dump();
  EXPECT_EQ(seen["psd_xlabel"], nlohmann::json({"frequency [Hz]"}));
  EXPECT_EQ(seen["psd_ylabel"], nlohmann::json({"PSD [(m/s²)²/Hz]"}));
  EXPECT_EQ(seen["trace_xlabel"], nlohmann::json({"time before now [ms]"}));
  EXPECT_EQ(seen["trace_ylabel"], nlohmann::json({"acceleration [m/s²]"}));
  EXPECT_GE(seen["psd_ticks"].get<int>(), 3);
  EXPECT_GE(seen["psd_yticks"].get<int>(), 2);
  EXPECT_TRUE(seen["logscale"].get<bool>());
  EXPECT_NE(seen["measured_dashed"], "null");     // dashed
  EXPECT_EQ(seen["simulated_pattern"], "null");   // solid
  // The overlay covers the live grid: nperseg 1024 gives 513 bins, merged by 3 into 171
  // (/api/live sends at most 256), DC left out: 170, every one with a simulated value.
  EXPECT_EQ(seen["simulated_points"].get<int>(), 170) << seen.dump();
  EXPECT_EQ(seen["measured_points"].get<int>(), 170) << seen.dump();
  // The simulated RMS shown is the point's (4 significant digits on the page).
  const auto pj = point.json();
  char x_rms[32];
  std::snprintf(x_rms, sizeof x_rms, "%.4g", pj["rms"]["x"].get<double>());
  ASSERT_EQ(seen["sim_rms"].size(), 3u);
  EXPECT_DOUBLE_EQ(std::stod(seen["sim_rms"][0].get<std::string>()), std::stod(x_rms)) << seen.dump();
  EXPECT_NE(seen["sim_note"].get<std::string>().find("run r88"), std::string::npos) << seen.dump();
  // The quick case's particles run at E x 0.001: flagged beside the simulated RMS and on the
  // study, in the words GET /api/sim's stiffness_scale gives.
  const auto sim = d.http("GET", "/api/sim").json();
  ASSERT_TRUE(sim["reduced_stiffness"].get<bool>()) << sim.dump();
  char flag[64];
  std::snprintf(flag, sizeof flag, "REDUCED STIFFNESS (E x %g)", sim["stiffness_scale"].get<double>());
  EXPECT_EQ(std::string(flag), "REDUCED STIFFNESS (E x 0.001)");
  EXPECT_EQ(seen["stiffness_flags"], nlohmann::json({flag, flag})) << seen.dump();
  EXPECT_EQ(seen["stiffness_flags_shown"], nlohmann::json({true, true})) << seen.dump();
  int done_rows = 0;
  for (const auto& q : seen["queue"]) done_rows += q.get<std::string>().find("done") != std::string::npos;
  EXPECT_EQ(done_rows, 2) << seen.dump();
  // Screenshot: the simulated series' red and the measured series' blue inside the PSD plot.
  const auto& box = seen["psd_box"];
  const auto px = nlohmann::json::parse(pdrig::test::run_command(
      std::string(PDRIG_PYTHON) + " " + PDRIG_SOURCE_DIR + "/tests/verification/daemon/inspect_dashboard_png.py " +
      png.string() + " " + std::to_string(box[0].get<double>()) + " " + std::to_string(box[1].get<double>()) + " " +
      std::to_string(box[2].get<double>()) + " " + std::to_string(box[3].get<double>())));
  EXPECT_EQ(px["width"], 1400);
  EXPECT_GT(px["red_in_plot"].get<int>(), 300) << px.dump();
  EXPECT_GT(px["blue_in_plot"].get<int>(), 150) << px.dump();
  EXPECT_EQ(d.stop(), 0);
}

// A twin at full stiffness (the quick case with damper.stiffness_scale = 1, nothing
// simulated) shows no reduced-stiffness flag: empty and not rendered. Its case name holds
// markup, which the page shows as text (no element, no handler run, no dialog).
TEST(DashboardBrowser, a_full_stiffness_twin_shows_no_reduced_stiffness_flag_and_its_case_name_as_text) {
  PDRIG_SKIP_UNLESS_PROGRAM("/usr/bin/chromium", "the headless browser that loads the dashboard");
  TempDir dir;
  nlohmann::json c = quick_case();
  c["damper"]["stiffness_scale"] = 1;
  const std::string markup = "full <img src=x onerror=\"window.pwned=1\"><script>window.pwned=2</script>";
  c["case"]["name"] = markup;
  write_twin_config(dir, c, "quick-real.json", 1);
  Daemon d(dir.path(), dir / "rig.json");
  ASSERT_TRUE(d.running()) << d.log();
  const auto sim = d.http("GET", "/api/sim").json();
  ASSERT_EQ(sim["stiffness_scale"].get<double>(), 1.0) << sim.dump();
  ASSERT_FALSE(sim["reduced_stiffness"].get<bool>());
  const std::string url = "http://127.0.0.1:" + std::to_string(d.port("http_port")) + "/";
  int code = 0;
  const std::string out = run_driver("dashboard_stiffness_cdp.mjs", url, dir, code);
  ASSERT_EQ(code, 0) << out << "\ndriver's stderr: " << text_of(dir / "driver-stderr.txt");
  const auto seen = nlohmann::json::parse(out);
  EXPECT_EQ(seen["stiffness_flags"], nlohmann::json({"", ""})) << seen.dump();
  EXPECT_EQ(seen["stiffness_flags_shown"], nlohmann::json({false, false})) << seen.dump();
  EXPECT_NE(seen["sim_case"].get<std::string>().find("case " + markup + " ("), std::string::npos) << seen.dump();
  EXPECT_EQ(seen["elements_in_case"], 0) << seen.dump();
  EXPECT_TRUE(seen["pwned"].is_null()) << seen.dump();
  EXPECT_EQ(seen["dialogs"], nlohmann::json::array()) << seen.dump();
  EXPECT_EQ(d.stop(), 0);
}
