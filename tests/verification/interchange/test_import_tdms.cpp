// NI TDMS import (daq/formats/tdms.hpp, tdms_source.hpp) against files written by
// tests/oracle/tdms_writer.py, an independent writer built from NI's published
// format description: non-interleaved and interleaved raw data, several segments
// (raw-data-only segments, "same as before" raw indexes, a big-endian segment, a
// count change, a new object list), properties for rate, unit and operating point,
// a string channel skipped, and broken files. Values are compared exactly: the
// writer prints the float64 each stored value converts to (int16, float32, float64
// all convert exactly), and a session holds that value rounded once to float32.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "daq/formats/tdms.hpp"
#include "daq/recording_reader.hpp"
#include "daq/session_input.hpp"
#include "tests/verification/interchange/interchange_support.hpp"

using nlohmann::json;
using pdrig::test::run_command;
namespace fs = std::filesystem;

namespace {

using namespace pdrig::test::interchange;

json write_case(const std::string& c, const fs::path& out) {
  return json::parse(run_command(std::string(PDRIG_PYTHON) + " " + source_dir + "/tests/oracle/tdms_writer.py " +
                                 c + " " + out.string()));
}

/// Every channel of `want` ({group: {channels: {name: values}}}) read back exactly.
void expect_reader_values(const fs::path& file, const json& want) {
  const pdrig::daq::TdmsFile f = pdrig::daq::read_tdms_file(file);
  for (const auto& [group, g] : want.items())
    for (const auto& [name, values] : g["channels"].items()) {
      const pdrig::daq::TdmsChannel* ch = nullptr;
      for (const auto& c : f.channels)
        if (c.group == group && c.name == name) ch = &c;
      ASSERT_NE(ch, nullptr) << group << "/" << name;
      ASSERT_EQ(ch->values.size(), values.size()) << group << "/" << name;
      for (std::size_t k = 0; k < values.size(); ++k)
        EXPECT_EQ(ch->values[k], values[k].get<double>()) << group << "/" << name << " " << k;
    }
}

}  // namespace

TEST(ImportTdms, reader_gets_every_value_of_each_layout) {
  pdrig::test::TempDir dir;
  for (const char* c : {"plain", "interleaved", "segments", "no_rate"}) {
    SCOPED_TRACE(c);
    const fs::path f = dir / (std::string(c) + ".tdms");
    expect_reader_values(f, write_case(c, f));
  }
  const fs::path f = dir / "segments.tdms";
  const auto t = pdrig::daq::read_tdms_file(f);
  EXPECT_EQ(t.segments, 5u);
  ASSERT_EQ(t.groups.size(), 2u);
  EXPECT_EQ(t.groups[1].name, "g'2");
  EXPECT_EQ(pdrig::daq::tdms_text(t.channels[0].properties, "note"), "changed count");
}

TEST(ImportTdms, plain_file_converts_with_rate_unit_and_operating_point_from_properties) {
  pdrig::test::TempDir dir;
  const fs::path f = dir / "bench.tdms", out = dir / "bench.h5";
  const json want = write_case("plain", f);
  run_command(pdrig_exe + " convert --quiet " + f.string() + " --out " + out.string());
  pdrig::daq::RecordingReader r(out);
  const auto& s = r.session();
  ASSERT_EQ(s.runs.size(), 1u);
  EXPECT_EQ(s.runs[0].label, "300rpm-88%");
  EXPECT_EQ(s.runs[0].speed_rpm, 300.0);
  EXPECT_EQ(s.runs[0].filling_rate, 0.88);
  ASSERT_EQ(s.sensors.size(), 1u);
  EXPECT_EQ(s.sensors[0].sample_rate_hz, 5000.0);
  EXPECT_EQ(s.sensors[0].unit, "m/s^2");
  EXPECT_EQ(s.sensors[0].axis_mapping, "x='300rpm-88%'/'x',y='300rpm-88%'/'y',z='300rpm-88%'/'z'");
  auto src = r.open_run(0);
  const std::vector<float> got = read_all(*src);
  const json& ch = want["300rpm-88%"]["channels"];
  ASSERT_EQ(got.size(), 3u * 100u);
  const char* names[] = {"x", "y", "z"};
  for (std::size_t k = 0; k < 100; ++k)
    for (std::size_t a = 0; a < 3; ++a)
      EXPECT_EQ(got[k * 3 + a], static_cast<float>(ch[names[a]][k].get<double>())) << k << "," << a;
}

TEST(ImportTdms, interleaved_four_channels_become_two_sensors) {
  pdrig::test::TempDir dir;
  const fs::path f = dir / "i.tdms";
  const json want = write_case("interleaved", f);
  const auto in = pdrig::daq::open_session_input(f, {}, {});
  ASSERT_EQ(in.info.sensors.size(), 2u);
  EXPECT_EQ(in.info.sensors[0].id, "sensor-1");
  EXPECT_EQ(in.info.sensors[1].id, "sensor-2");
  EXPECT_EQ(in.info.sensors[1].unit, "V");
  EXPECT_EQ(in.info.sensors[1].sample_rate_hz, 2560.0);
  ASSERT_EQ(in.info.runs.size(), 2u);
  auto src = in.open_run(1);
  const std::vector<float> got = read_all(*src);
  ASSERT_EQ(got.size(), 80u);
  for (std::size_t k = 0; k < 40; ++k) {
    EXPECT_EQ(got[2 * k], static_cast<float>(want["run b"]["channels"]["a3"][k].get<double>()));
    EXPECT_EQ(got[2 * k + 1], static_cast<float>(want["run b"]["channels"]["a4"][k].get<double>()));
  }
  // Chosen by name: one three-axis sensor and a single axis.
  pdrig::daq::ImportOptions o;
  o.channel_groups = {{"a4", "a1", "a2"}, {"a3"}};
  const auto in2 = pdrig::daq::open_session_input(f, o, {});
  EXPECT_EQ(in2.info.sensors[0].axis_mapping, "x='run b'/'a4',y='run b'/'a1',z='run b'/'a2'");
  EXPECT_EQ(in2.info.sensors[1].axes, (std::vector<std::string>{"x"}));
}

TEST(ImportTdms, segments_give_one_run_per_group) {
  pdrig::test::TempDir dir;
  const fs::path f = dir / "s.tdms";
  const json want = write_case("segments", f);
  const auto in = pdrig::daq::open_session_input(f, {}, {});
  ASSERT_EQ(in.info.runs.size(), 2u);
  EXPECT_EQ(in.info.runs[0].label, "g1");
  EXPECT_EQ(in.info.runs[1].label, "g'2");
  EXPECT_EQ(in.info.runs[1].speed_rpm, 600.0);
  EXPECT_EQ(in.info.sensors[0].unit, "g");
  EXPECT_EQ(in.info.sensors[0].sample_rate_hz, 1000.0);
  auto src = in.open_run(0);
  const std::vector<float> got = read_all(*src);
  ASSERT_EQ(got.size(), 70u);
  for (std::size_t k = 0; k < 35; ++k) {
    EXPECT_EQ(got[2 * k], want["g1"]["channels"]["a"][k].get<double>()) << k;
    EXPECT_EQ(got[2 * k + 1], want["g1"]["channels"]["b"][k].get<double>()) << k;
  }
}

TEST(ImportTdms, broken_files_fail_clearly_and_convert_writes_nothing) {
  pdrig::test::TempDir dir;
  struct Case {
    std::string name, args, expect;
  };
  const Case cases[] = {
      {"no_rate", "", "no wf_increment property (no time base): give --rate"},
      {"plain", "--rate 4000", "wrong rate: --rate 4000 Hz"},
      {"trunc_lead_in", "", "file ends inside the 28-byte lead-in"},
      {"bad_tag", "", "expected the tag \"TDSm\""},
      {"bad_version", "", "version 4711: expected 4712 or 4713"},
      {"trunc_raw", "", "(truncated file)"},
      {"trunc_meta", "", "(truncated file)"},
      {"bad_chunks", "", "not a whole number of"},
      {"incomplete", "", "0xFFFFFFFFFFFFFFFF"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path f = dir / (c.name + ".tdms"), out = dir / "out.h5";
    write_case(c.name, f);
    int code = 0;
    const std::string msg = run_command(pdrig_exe + " convert --quiet " + f.string() + " " + c.args +
                                            " --out " + out.string() + " 2>&1",
                                        &code);
    EXPECT_NE(code, 0);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
    EXPECT_NE(msg.find(f.string()), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(out));
  }
  const fs::path ok = dir / "no_rate.tdms", out = dir / "ok.h5";
  run_command(pdrig_exe + " convert --quiet " + ok.string() + " --rate 100 --out " + out.string());
  EXPECT_TRUE(fs::exists(out));
}
