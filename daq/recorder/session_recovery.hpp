#pragma once
// Rebuilds a live session that was cut short (kill, power cut, full disk) from its
// journal SESSION.h5.journal into a complete session file (docs/recording-format.md,
// "Recovery"), written atomically (RecordingWriter, atomic mode): every valid journal
// record up to the first damaged one, runs still open ending at the last frame.
// The report says per sensor what was recovered and what the cut file showed.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pdrig::daq::recorder {

struct SensorRecovery {
  std::string id;
  double sample_rate_hz = 0;
  std::int64_t frames = 0;          ///< rows in the rebuilt file
  std::size_t gaps = 0;             ///< gap rows in the rebuilt file
  std::int64_t lost_in_gaps = 0;    ///< frames the gaps mark as never received
  std::int64_t cut_file_rows = -1;  ///< valid rows the cut file showed; -1: missing or unreadable
};

struct RecoveryReport {
  std::filesystem::path journal, output;
  std::uint64_t journal_bytes = 0, valid_bytes = 0;
  std::string journal_end;          ///< "end of journal" or the damage reading stopped at
  std::string cut_file_error;       ///< why the cut file could not be read, if so
  std::size_t flushes = 0;          ///< flushes the journal recorded
  std::int64_t last_flush_utc_ns = 0;
  double flush_interval_s = 0;      ///< the session's bound on what a crash loses
  std::size_t runs = 0, open_runs = 0;
  std::vector<SensorRecovery> sensors;
};

/// The cut sessions of a folder: every SESSION.h5.journal in it (a clean stop
/// removes the journal), as the session file's path, sorted.
std::vector<std::filesystem::path> cut_sessions(const std::filesystem::path& folder);

/// Rebuilds the session of `journal` into `output` (may be the cut file itself: it is
/// replaced atomically). Throws FormatError if the journal has no session record.
RecoveryReport recover_session(const std::filesystem::path& journal, const std::filesystem::path& output);

}  // namespace pdrig::daq::recorder
