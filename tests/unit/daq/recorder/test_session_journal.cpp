// The session journal and recovery, on files: a journal damaged in its last flush
// (one flipped bit) is read up to the record before the damage and the rebuilt file
// holds exactly those rows; a clean commit removes the journal; runs open at the cut
// end at the last recovered row.
#include <gtest/gtest.h>

#include <fstream>

#include "daq/recorder/live_session.hpp"
#include "daq/recorder/session_recovery.hpp"
#include "daq/recording_reader.hpp"
#include "tests/support/temp_dir.hpp"

using namespace pdrig::daq;
using namespace pdrig::daq::recorder;
namespace fs = std::filesystem;

namespace {

SessionInfo session() {
  SessionInfo s;
  s.session_id = "journal-test";
  s.software_version = "pdrig test";
  s.start_utc_ns = 1'767'225'600'000'000'000;
  s.rig = {"rig", 30, 90};
  SensorInfo a;
  a.id = "cap-1";
  a.sample_rate_hz = 6400;
  a.axes = {"x", "y", "z"};
  s.sensors.push_back(a);
  return s;
}

std::vector<float> frames(std::size_t first, std::size_t n) {
  std::vector<float> v;
  for (std::size_t k = first; k < first + n; ++k)
    for (std::size_t a = 0; a < 3; ++a) v.push_back(static_cast<float>(k) * 0.5f + static_cast<float>(a) * 1e5f);
  return v;
}

std::vector<float> read_all(const fs::path& file) {
  RecordingReader r(file);
  auto src = r.open_sensor(0);
  std::vector<float> out, buf(3 * 4096);
  while (std::size_t n = src->read(buf)) out.insert(out.end(), buf.begin(), buf.begin() + 3 * n);
  return out;
}

}  // namespace

TEST(SessionJournal, a_flipped_bit_in_the_last_flush_drops_that_record_and_what_follows) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "cut.h5";
  std::uintmax_t after_first = 0;
  {
    LiveSession s(file, session(), 0.5);
    s.set_sensor_t0(0, 1'767'225'600'500'000'000);
    RunInfo r;
    r.label = "open-run";
    r.sensor_id = "cap-1";
    r.first_sample = 0;
    s.start_run(r);
    s.append(0, frames(0, 3000));
    s.add_gap(0, Gap{3000, 17, "sequence_gap"});
    s.flush();
    after_first = fs::file_size(journal_path(file));
    s.append(0, frames(3000, 2000));  // the damaged record
    s.append(0, frames(5000, 1000));  // valid, but after the damage
    s.flush();
  }  // destroyed without commit: a cut session
  {
    std::fstream j(journal_path(file), std::ios::in | std::ios::out | std::ios::binary);
    j.seekp(static_cast<std::streamoff>(after_first + 32 + 100));  // inside the payload of the damaged record
    char c = 0;
    j.seekg(j.tellp());
    j.get(c);
    j.seekp(static_cast<std::streamoff>(after_first + 32 + 100));
    j.put(static_cast<char>(c ^ 0x01));
  }
  EXPECT_EQ(cut_sessions(dir.path()), std::vector<fs::path>{file});
  const fs::path out = dir / "rebuilt.h5";
  const RecoveryReport rep = recover_session(journal_path(file), out);
  EXPECT_NE(rep.journal_end.find("CRC-32 mismatch"), std::string::npos) << rep.journal_end;
  EXPECT_EQ(rep.valid_bytes, after_first);
  ASSERT_EQ(rep.sensors.size(), 1u);
  EXPECT_EQ(rep.sensors[0].frames, 3000);
  EXPECT_EQ(rep.sensors[0].cut_file_rows, 6000);  // the HDF5 file itself was flushed twice
  EXPECT_EQ(rep.sensors[0].gaps, 1u);
  EXPECT_EQ(rep.flushes, 1u);
  RecordingReader r(out);
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(read_all(out), frames(0, 3000));
  ASSERT_EQ(r.session().runs.size(), 1u);
  EXPECT_EQ(r.session().runs[0].sample_count, 3000);  // open at the cut: ends at the last row
  ASSERT_EQ(r.session().gaps[0].size(), 1u);
  EXPECT_EQ(r.session().gaps[0][0].lost_samples, 17);
  EXPECT_EQ(r.session().sensors[0].t0_utc_ns, 1'767'225'600'500'000'000);
}

TEST(SessionJournal, a_clean_commit_removes_the_journal_and_leaves_a_complete_file) {
  pdrig::test::TempDir dir;
  const fs::path file = dir / "clean.h5";
  {
    LiveSession s(file, session(), 0.5);
    s.append(0, frames(0, 1500));
    s.flush();
    EXPECT_TRUE(fs::exists(journal_path(file)));
    s.append(0, frames(1500, 7));
    s.commit();
  }
  EXPECT_FALSE(fs::exists(journal_path(file)));
  EXPECT_TRUE(cut_sessions(dir.path()).empty());
  EXPECT_TRUE(RecordingReader(file).complete());
  EXPECT_EQ(read_all(file), frames(0, 1507));
}

TEST(SessionJournal, a_file_that_is_not_a_journal_is_refused_by_name) {
  pdrig::test::TempDir dir;
  std::ofstream(dir / "x.h5.journal") << "not a journal at all, just text that is long enough";
  try {
    recover_session(dir / "x.h5.journal", dir / "x.h5");
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("not a pdrig session journal"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "x.h5"));
}
