// The dashboard in a real browser (Debian's headless chromium over the DevTools
// protocol) while a replay streams into the daemon: live numbers appear and change
// (by server-sent events, and by polling when the browser lacks EventSource),
// and starting and stopping a run from the page creates the run with the form's
// values; its report link opens the report of the session with that run. Checked
// against the daemon's status API and the values typed, not against the page itself.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/support/temp_dir.hpp"
#include "tests/verification/daemon/daemon_harness.hpp"

using pdrig::test::Daemon;
using pdrig::test::TempDir;

TEST(DashboardBrowser, shows_live_numbers_and_starts_a_run_from_the_page) {
  if (!std::filesystem::exists("/usr/bin/chromium")) GTEST_SKIP() << "chromium not installed";
  TempDir dir;
  std::ofstream(dir / "rig.json") << pdrig::test::daemon_config(dir / "rec");
  Daemon d(dir.path(), dir / "rig.json");
  ASSERT_TRUE(d.running()) << d.log();
  const std::string replay = std::string("exec ") + PDRIG_BINARY + " replay " + PDRIG_SOURCE_DIR +
                             "/recordings/synthetic-bench-session.h5 --to 127.0.0.1:" +
                             std::to_string(d.port("binary_tcp_port")) + " --speed 1 --no-runs --quiet";
  pid_t rp = pdrig::test::spawn_shell(replay);
  ASSERT_GT(rp, 0);
  const std::string url = "http://127.0.0.1:" + std::to_string(d.port("http_port")) + "/";
  int code = 0;
  const std::string out = pdrig::test::run_command("node --experimental-websocket " + std::string(PDRIG_SOURCE_DIR) +
                                                       "/tests/verification/daemon/dashboard_cdp.mjs " + url + " " +
                                                       (dir / "chromium-profile").string() + " 2>/dev/null",
                                                   &code);
  kill(rp, SIGKILL);
  waitpid(rp, nullptr, 0);
  ASSERT_EQ(code, 0) << out;
  const auto seen = nlohmann::json::parse(out);
  EXPECT_TRUE(seen["ok"].get<bool>());
  EXPECT_GT(seen["frames2"].get<double>(), seen["frames1"].get<double>());
  EXPECT_GE(seen["psd_lines"].get<int>(), 3);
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
