// Live recording mode of the HDF5 writer: written in place, readable after kill -9 up to
// the last flush (checked with pdrig's reader and independently with h5py), complete
// after a clean commit. The writer runs in a forked child so the kill is real.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "daq/recording_reader.hpp"
#include "daq/recording_writer.hpp"
#include "tests/support/temp_dir.hpp"

using namespace pdrig::daq;
namespace fs = std::filesystem;

namespace {

SessionInfo session() {
  SessionInfo s;
  s.session_id = "live-test";
  s.software_version = "pdrig test";
  s.start_utc_ns = 1'767'225'600'000'000'000;
  s.rig = {"rig", 30, 90};
  return s;
}

SensorInfo sensor() {
  SensorInfo a;
  a.id = "cap-1";
  a.sample_rate_hz = 6400;
  a.axes = {"x", "y", "z"};
  return a;
}

float value(std::size_t k, std::size_t a) { return static_cast<float>(k) * 0.25f + static_cast<float>(a) * 1e5f; }

std::vector<float> frames(std::size_t first, std::size_t n) {
  std::vector<float> v;
  for (std::size_t k = first; k < first + n; ++k)
    for (std::size_t a = 0; a < 3; ++a) v.push_back(value(k, a));
  return v;
}

std::vector<float> read_all(const RecordingReader& r) {
  auto src = r.open_sensor(0);
  std::vector<float> out, buf(3 * 4096);
  while (std::size_t n = src->read(buf)) out.insert(out.end(), buf.begin(), buf.begin() + 3 * n);
  return out;
}

RunInfo run(const std::string& label, std::int64_t first) {
  RunInfo r;
  r.label = label;
  r.sensor_id = "cap-1";
  r.speed_rpm = 300;
  r.filling_rate = 0.88;
  r.particle_material = "tungsten";
  r.particle_diameter_m = 0.002;
  r.first_sample = first;
  r.start_utc_ns = 42;
  return r;
}

}  // namespace

TEST(LiveRecording, clean_commit_gives_a_complete_file_with_runs_and_gaps) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "live.h5";
  {
    RecordingWriter w(file, session(), WriteMode::live);
    EXPECT_TRUE(fs::exists(file));  // in place, no temporary name
    w.add_sensor(sensor());
    w.append(0, frames(0, 10000));
    w.flush();
    auto r0 = w.start_run(run("a", 10000));
    w.append(0, frames(10000, 5000));
    w.add_gap(0, Gap{15000, 7, "sequence_gap"});
    w.flush();
    w.stop_run(r0, 15000);
    auto r1 = w.start_run(run("b", 15000));
    w.append(0, frames(15000, 3));
    (void)r1;  // left open: commit stops it at the end
    w.commit();
  }
  RecordingReader r(file);
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(read_all(r), frames(0, 15003));
  ASSERT_EQ(r.session().runs.size(), 2u);
  EXPECT_EQ(r.session().runs[0].first_sample, 10000);
  EXPECT_EQ(r.session().runs[0].sample_count, 5000);
  EXPECT_EQ(r.session().runs[1].first_sample, 15000);
  EXPECT_EQ(r.session().runs[1].sample_count, 3);
  EXPECT_EQ(r.session().runs[1].particle_material, "tungsten");
  ASSERT_EQ(r.session().gaps[0].size(), 1u);
  EXPECT_EQ(r.session().gaps[0][0].lost_samples, 7);
  EXPECT_EQ(r.session().gaps[0][0].reason, "sequence_gap");
}

TEST(LiveRecording, refuses_to_overwrite_an_existing_file) {
  pdrig::test::TempDir dir;
  std::ofstream(dir / "x.h5") << "x";
  EXPECT_THROW(RecordingWriter(dir / "x.h5", session(), WriteMode::live), FormatError);
}

TEST(LiveRecording, kill_minus_nine_leaves_everything_up_to_the_last_flush) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "crash.h5";
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    RecordingWriter w(file, session(), WriteMode::live);
    w.add_sensor(sensor());
    w.set_sensor_t0(0, 1'767'225'600'500'000'000);
    w.append(0, frames(0, 20000));
    auto r0 = w.start_run(run("first", 0));
    w.append(0, frames(20000, 100));
    w.add_gap(0, Gap{20100, 5, "udp_overrun"});
    w.flush();
    w.stop_run(r0, 20100);
    w.start_run(run("second", 20100));
    w.append(0, frames(20100, 1000));
    w.flush();                          // state on disk: 21100 frames, run 2 open with 1000
    w.append(0, frames(21100, 50000));  // buffered, never flushed
    char c = 1;
    if (write(ready[1], &c, 1) != 1) _exit(3);
    pause();
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  RecordingReader r(file);
  EXPECT_FALSE(r.complete());
  EXPECT_EQ(read_all(r), frames(0, 21100));
  EXPECT_EQ(r.session().sensors[0].t0_utc_ns, 1'767'225'600'500'000'000);
  ASSERT_EQ(r.session().runs.size(), 2u);
  EXPECT_EQ(r.session().runs[0].label, "first");
  EXPECT_EQ(r.session().runs[0].sample_count, 20100);
  EXPECT_EQ(r.session().runs[1].label, "second");
  EXPECT_EQ(r.session().runs[1].first_sample, 20100);
  EXPECT_EQ(r.session().runs[1].sample_count, 1000);
  ASSERT_EQ(r.session().gaps[0].size(), 1u);
  EXPECT_EQ(r.session().gaps[0][0].reason, "udp_overrun");

  // Independent reader: h5py opens the cut file and sees the same.
  const std::string py = std::string(PDRIG_PYTHON) + " -c \"import h5py,numpy as np\n"
      "f=h5py.File('" + file.string() + "','r')\n"
      "a=f['sensors/cap-1/acceleration'][:]\n"
      "k=np.arange(21100,dtype=np.float32)\n"
      "assert a.shape==(21100,3), a.shape\n"
      "assert (a[:,0]==k*np.float32(0.25)).all() and (a[:,2]==k*np.float32(0.25)+np.float32(2e5)).all()\n"
      "assert f.attrs['complete']==0\n"
      "r=f['runs/run_0001'].attrs\n"
      "assert r['stopped']==0 and r['sample_count']==1000\n"
      "assert f['runs/run_0000'].attrs['stopped']==1\n"
      "assert f['sensors/cap-1/gaps'][0]['reason']==b'udp_overrun'\n"
      "print('ok')\"";
  EXPECT_EQ(pdrig::test::run_command(py), "ok\n");
}
