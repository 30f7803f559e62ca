// Runs by a schedule in the daemon's config, tested through a replay of the sample
// session without its own run markers (--no-runs). On the sample clock of a sensor a
// run at at_s starts exactly at frame at_s x rate after that sensor's first frame and
// lasts duration_s x rate frames, whatever the replay speed: no tolerance (every
// at_s x 6400 Hz below is an integer), checked with h5py against the original rows.
// On the daemon's wall clock the run lasts duration_s of real time, within the
// recorder's 50 ms wake-up and the replay's 40 ms messages. Config errors name the key.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/support/temp_dir.hpp"
#include "tests/verification/daemon/daemon_harness.hpp"

using pdrig::test::Daemon;
using pdrig::test::TempDir;
using pdrig::test::run_command;
namespace fs = std::filesystem;

namespace {

const std::string& sample = pdrig::test::sample_session;
constexpr std::uint64_t sample_frames = pdrig::test::sample_session_frames;

/// The test config with a "schedule" object added.
fs::path config_with_schedule(const TempDir& dir, const std::string& schedule) {
  std::string cfg = pdrig::test::daemon_config(dir / "rec");
  cfg.insert(cfg.rfind('}'), ",\n  \"schedule\": " + schedule + "\n");
  std::ofstream(dir / "rig.json") << cfg;
  return dir / "rig.json";
}

std::string serve_error(const TempDir& dir, const std::string& schedule) {
  int code = 0;
  const std::string out = run_command(std::string(PDRIG_BINARY) + " serve --config " +
                                          config_with_schedule(dir, schedule).string() + " --ephemeral-ports 2>&1",
                                      &code);
  EXPECT_NE(code, 0) << out;
  return out;
}

}  // namespace

TEST(DaemonSchedule, sample_clock_runs_start_and_stop_at_exact_frames_of_a_replay) {
  TempDir dir;
  // 16000 frames is inside a 256-frame replay message (the block is split there);
  // 12800 and 25600 fall on message boundaries.
  Daemon d(dir.path(), config_with_schedule(dir, R"J({"relative_to": "first_sample", "sensor": "bearing-cap", "runs": [
      {"at_s": 0, "duration_s": 2, "label": "s300-0", "speed_rpm": 300, "filling_rate": 0},
      {"at_s": 2.5, "duration_s": 1.25, "label": "s600-88", "speed_rpm": 600, "filling_rate": 0.88,
       "particle_material": "tungsten", "particle_diameter_m": 0.002},
      {"at_s": 4, "label": "open-ended", "speed_rpm": 1000, "filling_rate": 0.5}]})J"));
  ASSERT_TRUE(d.running()) << d.log();
  EXPECT_EQ(d.status()["schedule"]["pending_events"], 5);
  run_command(std::string(PDRIG_BINARY) + " replay " + sample + " --to 127.0.0.1:" +
              std::to_string(d.port("binary_tcp_port")) + " --speed max --no-runs --quiet");
  ASSERT_TRUE(d.wait_recorded(sample_frames, 30)) << d.status().dump();
  const auto st = d.status();
  EXPECT_EQ(st["schedule"]["pending_events"], 0);
  ASSERT_EQ(st["runs"].size(), 3u) << st.dump();
  EXPECT_NE(d.log().find("comp=schedule msg=\"run start 's600-88' for bearing-cap at frame 16000 (t = 2.5 s)\""),
            std::string::npos)
      << d.log();
  EXPECT_EQ(d.stop(), 0);
  const std::string py = std::string(PDRIG_PYTHON) + " -c \"import h5py,numpy as np\n"
      "f=h5py.File('" + d.session_file() + "'); o=h5py.File('" + sample + "')\n"
      "t0=int(o['sensors/bearing-cap'].attrs['t0_utc_ns'])\n"
      "exp=[('s300-0',0,12800,300,0.0,''),('s600-88',16000,8000,600,0.88,'tungsten'),('open-ended',25600,294912-25600,1000,0.5,'')]\n"
      "assert int(f['runs'].attrs['count'])==3 if 'count' in f['runs'].attrs else len(f['runs'])==3\n"
      "for k,(lab,a,n,rpm,fill,mat) in enumerate(exp):\n"
      "  r=f['runs/run_%04d'%k].attrs\n"
      "  got=(r['label'],int(r['first_sample']),int(r['sample_count']),float(r['speed_rpm']),float(r['filling_rate']),r['particle_material'])\n"
      "  assert got==(lab,a,n,rpm,fill,mat), (k,got)\n"
      "  assert int(r['stopped'])==1 and r['sensor_id']=='bearing-cap', dict(r)\n"
      "  assert int(r['start_utc_ns'])==t0+a*1000000000//6400, (k,int(r['start_utc_ns'])-t0)\n"
      "assert f['runs/run_0001'].attrs['particle_diameter_m']==0.002\n"
      "assert np.isnan(f['runs/run_0000'].attrs['particle_diameter_m'])\n"
      "x=f['sensors/bearing-cap/acceleration'][:]; y=o['sensors/bearing-cap/acceleration'][:]\n"
      "assert x.shape==y.shape and (x.view(np.uint32)==y.view(np.uint32)).all()\n"
      "print('ok')\" 2>&1";
  EXPECT_EQ(run_command(py), "ok\n");
}

TEST(DaemonSchedule, daemon_start_clock_runs_last_their_duration_in_real_time) {
  TempDir dir;
  // The run starts 3 s after the daemon: `pdrig replay` itself takes up to ~1.5 s to
  // start on a loaded machine (it loads ~150 shared libraries), and the run must begin
  // while the stream flows for its length to be checked.
  Daemon d(dir.path(), config_with_schedule(dir, R"J({"relative_to": "daemon_start", "runs": [
      {"at_s": 3.0, "duration_s": 1.0, "label": "wall-1s", "speed_rpm": 450, "filling_rate": 0.5}]})J"));
  ASSERT_TRUE(d.running()) << d.log();
  pid_t rp = pdrig::test::spawn_shell(std::string("exec ") + PDRIG_BINARY + " replay " + sample + " --to 127.0.0.1:" +
                                      std::to_string(d.port("binary_tcp_port")) + " --speed 1 --no-runs --quiet");
  ASSERT_GT(rp, 0);
  bool stopped = false;
  for (int i = 0; i < 200 && !stopped; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto runs = d.status()["runs"];
    stopped = runs.size() == 1 && !runs[0]["open"].get<bool>();
  }
  kill(rp, SIGKILL);
  waitpid(rp, nullptr, 0);
  ASSERT_TRUE(stopped) << d.status().dump();
  const auto run = d.status()["runs"][0];
  EXPECT_EQ(run["label"], "wall-1s");
  EXPECT_EQ(run["speed_rpm"], 450.0);
  // 1 s at 6400 Hz = 6400 frames; start and stop each land up to 50 ms (recorder
  // wake-up) plus one 40 ms replay message late, and a loaded machine may delay a
  // message further: +-0.25 s covers both ends with margin.
  EXPECT_NEAR(run["sample_count"].get<double>(), 6400, 1600) << run.dump();
  EXPECT_EQ(d.stop(), 0);
}

TEST(DaemonSchedule, config_errors_name_the_schedule_key) {
  TempDir dir;
  EXPECT_NE(serve_error(dir, R"J({"relative_to": "first_sample", "sensor": "nope", "runs": [{"at_s": 0}]})J")
                .find("schedule.sensor"),
            std::string::npos);
  const std::string overlap = serve_error(dir, R"J({"relative_to": "first_sample", "sensor": "bearing-cap", "runs": [
      {"at_s": 0, "duration_s": 2}, {"at_s": 1.5, "duration_s": 1}]})J");
  EXPECT_NE(overlap.find("schedule.runs[1].at_s"), std::string::npos) << overlap;
  EXPECT_NE(overlap.find("the end of the previous run"), std::string::npos) << overlap;
  const std::string fill = serve_error(dir, R"J({"relative_to": "daemon_start", "runs": [{"at_s": 0, "filling_rate": 88}]})J");
  EXPECT_NE(fill.find("schedule.runs[0].filling_rate"), std::string::npos) << fill;
  const std::string unknown = serve_error(dir, R"J({"relative_to": "daemon_start", "runs": [{"at_s": 0, "speed": 300}]})J");
  EXPECT_NE(unknown.find("speed"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("schedule.runs[0]"), std::string::npos) << unknown;
  const std::string clock = serve_error(dir, R"J({"relative_to": "sunrise", "runs": [{"at_s": 0}]})J");
  EXPECT_NE(clock.find("schedule.relative_to"), std::string::npos) << clock;
  const std::string sensor_id = serve_error(dir, R"J({"relative_to": "daemon_start", "runs": [{"at_s": 0, "sensor_id": "x"}]})J");
  EXPECT_NE(sensor_id.find("schedule.runs[0].sensor_id"), std::string::npos) << sensor_id;
}
