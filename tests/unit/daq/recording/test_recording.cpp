#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <vector>

#include "daq/recording_reader.hpp"
#include "daq/recording_writer.hpp"
#include "tests/support/temp_dir.hpp"

using namespace pdrig::daq;
namespace fs = std::filesystem;

namespace {

SessionInfo make_session() {
  SessionInfo s;
  s.session_id = "bench-2026-12-12";
  s.description = "unit test";
  s.source = "measured";
  s.software_version = "pdrig test";
  s.start_utc_ns = 1'765'526'400'000'000'000;  // 2025-12-12T08:00:00Z
  s.rig = {"gear rig", 30, 90};
  SensorInfo a;
  a.id = "cap-1";
  a.location = "bearing cap, test gear side";
  a.sample_rate_hz = 6400;
  a.axes = {"x", "y", "z"};
  a.unit = "m/s^2";
  a.sensitivity = "100 mV/g";
  a.axis_mapping = "x=col2,y=col3,z=col4";
  a.t0_utc_ns = s.start_utc_ns;
  s.sensors = {a};
  RunInfo r1{"300rpm-0%", "cap-1", 300, 0.0, "", unknown, 0, 10000, s.start_utc_ns};
  RunInfo r2{"300rpm-88%", "cap-1", 300, 0.88, "tungsten", 0.002, 10000, 10000, s.start_utc_ns};
  s.runs = {r1, r2};
  s.gaps = {{Gap{12345, 64, "sequence_gap"}}};
  return s;
}

// Frame k, axis a: a deterministic, non-repeating value exactly representable in float.
float sample(std::size_t k, std::size_t a) { return static_cast<float>((k % 1000) * 0.5 + a * 1000.0 + k / 1000); }

std::vector<float> make_samples(std::size_t frames) {
  std::vector<float> v(frames * 3);
  for (std::size_t k = 0; k < frames; ++k)
    for (std::size_t a = 0; a < 3; ++a) v[k * 3 + a] = sample(k, a);
  return v;
}

}  // namespace

TEST(Recording, round_trip_keeps_every_sample_and_attribute) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "session.h5";
  const std::size_t frames = 20000;  // not a multiple of the chunk size
  write_recording(file, make_session(), {make_samples(frames)});

  RecordingReader r(file);
  EXPECT_TRUE(r.complete());
  const SessionInfo& s = r.session();
  EXPECT_EQ(s.session_id, "bench-2026-12-12");
  EXPECT_EQ(s.rig.driver_teeth, 30);
  ASSERT_EQ(s.sensors.size(), 1u);
  EXPECT_EQ(s.sensors[0].location, "bearing cap, test gear side");
  EXPECT_DOUBLE_EQ(s.sensors[0].sample_rate_hz, 6400);
  ASSERT_EQ(s.runs.size(), 2u);
  EXPECT_EQ(s.runs[1].label, "300rpm-88%");
  EXPECT_DOUBLE_EQ(s.runs[1].filling_rate, 0.88);
  EXPECT_TRUE(std::isnan(s.runs[0].particle_diameter_m));
  ASSERT_EQ(s.gaps[0].size(), 1u);
  EXPECT_EQ(s.gaps[0][0].sample_index, 12345);
  EXPECT_EQ(s.gaps[0][0].reason, "sequence_gap");

  auto src = r.open_run(1);
  std::vector<float> buf(3 * 777);  // odd block size on purpose
  std::size_t k = 10000, n;
  while ((n = src->read(buf)) > 0)
    for (std::size_t i = 0; i < n; ++i, ++k)
      for (std::size_t a = 0; a < 3; ++a) ASSERT_EQ(buf[i * 3 + a], sample(k, a)) << "frame " << k;
  EXPECT_EQ(k, 20000u);
}

TEST(Recording, unfinished_writer_leaves_no_file_behind) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "session.h5";
  {
    RecordingWriter w(file, make_session());
    std::size_t s = w.add_sensor(make_session().sensors[0]);
    w.append(s, make_samples(5000));
    w.flush();
  }  // destroyed without commit, as when a convert fails half-way
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(fs::is_empty(dir.path())) << "temporary file left in " << dir.path();
}

TEST(Recording, run_outside_the_recorded_samples_is_rejected_and_nothing_written) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "session.h5";
  SessionInfo s = make_session();
  s.runs[1].sample_count = 99999;
  try {
    write_recording(file, s, {make_samples(20000)});
    FAIL() << "expected an error";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("run 1 (300rpm-88%)"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(Recording, existing_file_survives_a_failed_rewrite) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "session.h5";
  write_recording(file, make_session(), {make_samples(20000)});
  const auto size = fs::file_size(file);
  SessionInfo bad = make_session();
  bad.runs[0].sensor_id = "nope";
  EXPECT_THROW(write_recording(file, bad, {make_samples(20000)}), FormatError);
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(fs::file_size(file), size);
  EXPECT_EQ(RecordingReader(file).session().runs.size(), 2u);
}

TEST(Recording, bad_sensor_id_is_rejected) {
  pdrig::test::TempDir dir;
  RecordingWriter w(dir / "x.h5", make_session());
  SensorInfo si = make_session().sensors[0];
  si.id = "cap/1";
  EXPECT_THROW(w.add_sensor(si), FormatError);
}

TEST(Recording, bad_sample_rate_is_rejected_with_its_value) {
  pdrig::test::TempDir dir;
  RecordingWriter w(dir / "x.h5", make_session());
  SensorInfo si = make_session().sensors[0];
  si.sample_rate_hz = -6400;
  try {
    w.add_sensor(si);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("sensor cap-1: sample_rate_hz = -6400 Hz: must be finite and > 0"),
              std::string::npos)
        << e.what();
  }
}

// The report's provenance tables show these (compare::analyze_session's metadata).
// The /simulation group is written by h5py, as a simulator other than pdrig's would.
TEST(Recording, reader_lists_root_and_simulation_attributes_as_text) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "session.h5";
  write_recording(file, make_session(), {make_samples(20000)});
  pdrig::test::run_command(std::string(PDRIG_PYTHON) +
                           " -c \"import h5py, numpy, sys; g = h5py.File(sys.argv[1], 'a').create_group('simulation'); "
                           "g.attrs['case'] = 'quick'; g.attrs['dt_s'] = 2.5e-7; g.attrs['steps'] = numpy.int64(40); "
                           "g.attrs['modes'] = [1, 2]\" " + file.string());
  const auto attrs = RecordingReader(file).attributes_as_text();
  const std::map<std::string, std::string> m(attrs.begin(), attrs.end());
  EXPECT_EQ(m.at("format"), "pdrig-session");
  EXPECT_EQ(m.at("format_version"), "1");
  EXPECT_EQ(m.at("session_id"), "bench-2026-12-12");
  EXPECT_EQ(m.at("simulation/case"), "quick");
  EXPECT_EQ(m.at("simulation/dt_s"), "2.5e-07");
  EXPECT_EQ(m.at("simulation/steps"), "40");
  EXPECT_EQ(m.at("simulation/modes"), "(array)");
  // Root attributes first, then /simulation's, each in name order.
  ASSERT_EQ(attrs.size(), m.size());
  const std::size_t root = attrs.size() - 4;
  for (std::size_t i = 0; i < attrs.size(); ++i) EXPECT_EQ(attrs[i].first.rfind("simulation/", 0) == 0, i >= root);
  for (std::size_t i = 1; i < attrs.size(); ++i) {
    if (i != root) {
      EXPECT_LT(attrs[i - 1].first, attrs[i].first);
    }
  }
}

TEST(Recording, reader_rejects_files_that_are_not_sessions) {
  pdrig::test::TempDir dir;
  const fs::path text = dir / "notes.h5";
  { std::ofstream(text) << "hello"; }
  try {
    RecordingReader r(text);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("not an HDF5 file"), std::string::npos);
  }
  EXPECT_THROW(RecordingReader(dir / "missing.h5"), FormatError);
}

// The layout is documented in docs/recording-format.md; h5py reads it with no pdrig code.
TEST(Recording, h5py_reads_the_documented_layout) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "session.h5";
  const std::size_t frames = 20000;
  std::vector<float> samples = make_samples(frames);
  write_recording(file, make_session(), {samples});

  std::string out = pdrig::test::run_command(std::string(PDRIG_PYTHON) + " " PDRIG_SOURCE_DIR
                                             "/tests/oracle/read_recording.py " + file.string());
  auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["root"]["format"], "pdrig-session");
  EXPECT_EQ(j["root"]["format_version"], 1);
  EXPECT_EQ(j["root"]["source"], "measured");
  EXPECT_EQ(j["root"]["start_utc"], "2025-12-12T08:00:00.000000000Z");
  EXPECT_EQ(j["rig"]["driven_teeth"], 90);
  const auto& s = j["sensors"]["cap-1"];
  EXPECT_EQ(s["dtype"], "float32");
  EXPECT_EQ(s["shape"], nlohmann::json({20000, 3}));
  EXPECT_EQ(s["compression"], "gzip");
  EXPECT_TRUE(s["shuffle"].get<bool>());
  EXPECT_EQ(s["dataset_attrs"]["unit"], "m/s^2");
  EXPECT_EQ(s["dataset_attrs"]["axis"], "x,y,z");
  EXPECT_DOUBLE_EQ(s["dataset_attrs"]["sample_rate_hz"].get<double>(), 6400);
  EXPECT_EQ(s["attrs"]["sensitivity"], "100 mV/g");
  EXPECT_EQ(s["gaps"], nlohmann::json::parse(R"([[12345, 64, "sequence_gap"]])"));
  for (std::size_t a = 0; a < 3; ++a) {
    double sum = 0;
    for (std::size_t k = 0; k < frames; ++k) sum += samples[k * 3 + a];
    EXPECT_DOUBLE_EQ(s["sum"][a].get<double>(), sum);
    EXPECT_DOUBLE_EQ(s["last"][a].get<double>(), samples[(frames - 1) * 3 + a]);
  }
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][1]["label"], "300rpm-88%");
  EXPECT_DOUBLE_EQ(j["runs"][1]["filling_rate"].get<double>(), 0.88);
  EXPECT_DOUBLE_EQ(j["runs"][1]["particle_diameter_m"].get<double>(), 0.002);
  EXPECT_TRUE(j["runs"][0]["particle_diameter_m"].is_null());  // NaN = unknown
  EXPECT_EQ(j["runs"][1]["first_sample"], 10000);
  EXPECT_EQ(j["runs"][1]["sample_count"], 10000);
}
