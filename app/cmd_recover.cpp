// pdrig recover: rebuilds live sessions cut short (kill, power cut, full disk) from
// their journals into complete session files (docs/recording-format.md, "Recovery").
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "daq/recorder/live_session.hpp"
#include "daq/recorder/session_recovery.hpp"

namespace pdrig::app {

namespace fs = std::filesystem;

namespace {

nlohmann::json report_json(const daq::recorder::RecoveryReport& r) {
  nlohmann::json sensors = nlohmann::json::array();
  for (const auto& s : r.sensors)
    sensors.push_back({{"id", s.id},
                       {"recovered_frames", s.frames},
                       {"recovered_s", s.sample_rate_hz > 0 ? s.frames / s.sample_rate_hz : 0.0},
                       {"cut_file_frames", s.cut_file_rows < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.cut_file_rows)},
                       {"gaps", s.gaps},
                       {"lost_in_gaps_frames", s.lost_in_gaps}});
  return {{"journal", r.journal.string()},
          {"output", r.output.string()},
          {"journal_bytes", r.journal_bytes},
          {"journal_valid_bytes", r.valid_bytes},
          {"journal_end", r.journal_end},
          {"cut_file_error", r.cut_file_error},
          {"flushes", r.flushes},
          {"last_flush_utc", r.last_flush_utc_ns ? daq::format_utc(r.last_flush_utc_ns) : ""},
          {"flush_interval_s", r.flush_interval_s},
          {"runs", r.runs},
          {"runs_open_at_the_cut", r.open_runs},
          {"sensors", sensors}};
}

void print_report(const daq::recorder::RecoveryReport& r) {
  std::printf("recovered %s from %s\n", r.output.c_str(), r.journal.c_str());
  std::printf("  journal: %llu of %llu bytes valid (%s); %zu flushes, the last at %s\n",
              static_cast<unsigned long long>(r.valid_bytes), static_cast<unsigned long long>(r.journal_bytes),
              r.journal_end.c_str(), r.flushes,
              r.last_flush_utc_ns ? daq::format_utc(r.last_flush_utc_ns).c_str() : "-");
  if (!r.cut_file_error.empty()) std::printf("  cut file: not readable (%s)\n", r.cut_file_error.c_str());
  for (const auto& s : r.sensors) {
    std::printf("  sensor %s: %lld frames (%.3f s) recovered", s.id.c_str(), static_cast<long long>(s.frames),
                s.sample_rate_hz > 0 ? s.frames / s.sample_rate_hz : 0.0);
    if (s.cut_file_rows >= 0)
      std::printf(", the cut file showed %lld (+%lld)", static_cast<long long>(s.cut_file_rows),
                  static_cast<long long>(s.frames - s.cut_file_rows));
    std::printf("; %zu gaps (%lld frames never received)\n", s.gaps, static_cast<long long>(s.lost_in_gaps));
  }
  std::printf("  runs: %zu (%zu open at the cut, ended at their sensor's last frame)\n", r.runs, r.open_runs);
  std::printf("  lost: what the sensors sent after the last flush (at most the flush interval, %.3g s, plus\n"
              "  what was in flight); it never reached the disk.\n",
              r.flush_interval_s);
}

}  // namespace

int run_recover(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig recover SESSION.h5|SESSION.h5.journal|FOLDER [options]\n\n"
      "Rebuilds a live session cut short (kill -9, power cut, full disk) from its journal\n"
      "SESSION.h5.journal into a complete session file (complete = 1, recovered_from = the\n"
      "journal), written atomically, and reports per sensor what was recovered and what the\n"
      "cut file showed. Without --out the cut SESSION.h5 is replaced and the journal removed;\n"
      "a FOLDER recovers every cut session in it (every *.h5.journal). See\n"
      "docs/recording-format.md, \"Recovery\". Examples:\n"
      "  pdrig recover recordings/bench-20261216T101500Z.h5\n"
      "  pdrig recover /var/lib/pdrig/sessions\n"
      "  pdrig recover cut.h5 --out rebuilt.h5 --json";
  po::options_description opts;
  opts.add_options()
    ("input", po::value<std::string>(), "session file, journal or folder")
    ("out,o", po::value<std::string>(), "write the rebuilt session here instead (keeps the cut file and journal)")
    ("keep-journal", po::bool_switch(), "do not remove the journal after recovering in place")
    ("json", po::bool_switch(), "print the report as JSON (one object per session, in an array)");
  po::positional_options_description pos;
  pos.add("input", 1);
  auto vm = parse(argc, argv, usage, opts, pos);
  if (!vm) return 0;
  if (!vm->count("input")) throw config::ConfigError("no SESSION.h5, journal or FOLDER given (see pdrig recover --help)");
  const fs::path input = (*vm)["input"].as<std::string>();
  std::vector<fs::path> sessions;
  if (fs::is_directory(input)) {
    sessions = daq::recorder::cut_sessions(input);
    if (vm->count("out")) throw config::ConfigError("--out needs one session, not the folder " + input.string());
  } else if (input.string().ends_with(daq::recorder::journal::suffix)) {
    const std::string s = input.string();
    sessions.push_back(s.substr(0, s.size() - std::string(daq::recorder::journal::suffix).size()));
  } else {
    sessions.push_back(input);
  }
  nlohmann::json all = nlohmann::json::array();
  for (const fs::path& session : sessions) {
    const fs::path journal = daq::recorder::journal_path(session);
    if (!fs::exists(journal))
      throw config::ConfigError(session.string() + ": no journal " + journal.string() +
                                " (a session closed cleanly has none; nothing to recover)");
    const fs::path out = vm->count("out") ? fs::path((*vm)["out"].as<std::string>()) : session;
    const auto report = daq::recorder::recover_session(journal, out);
    if (!vm->count("out") && !(*vm)["keep-journal"].as<bool>()) fs::remove(journal);
    if ((*vm)["json"].as<bool>())
      all.push_back(report_json(report));
    else
      print_report(report);
  }
  if ((*vm)["json"].as<bool>()) std::cout << all.dump(2) << "\n";
  if (sessions.empty() && !(*vm)["json"].as<bool>()) std::printf("no cut session in %s\n", input.c_str());
  return 0;
}

}  // namespace pdrig::app
