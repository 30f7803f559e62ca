#pragma once
// Reports of the sessions in the daemon's recording folder, served over HTTP
// (GET /report?session=NAME, GET /api/sessions). NAME is a plain file name in the
// recording folder ("bench-20260101T120000Z.h5"); anything else (a path separator, a
// leading dot, "..", a name that resolves outside the folder through a link, not .h5)
// is refused with 400, a missing file with 404 (the HTTP server logs each refusal). The page is
// compare::render_report_html of the session, as `pdrig report` writes it. The file
// being recorded is first copied as of its last flush (Acquisition::snapshot_live_file)
// so the analysis never reads a half-flushed file and never stalls the recorder for
// longer than the copy.
// Threading: render() is slow (it analyses every run) and runs on the HTTP server's
// report worker thread, never on its io thread; everything here is const or local.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "app/server/acquisition.hpp"
#include "app/server/log.hpp"
#include "app/server/sim_twin.hpp"
#include "config/analysis_config.hpp"

namespace pdrig::app::server {

/// A refused request: HTTP status and the message for {"error": ...}.
struct RequestError : std::runtime_error {
  RequestError(int http_status, const std::string& message) : std::runtime_error(message), status(http_status) {}
  int status;
};

class SessionReports {
 public:
  /// With a live twin, the report compares the session with the twin's stored points
  /// that pair with its runs (SimTwin::merged_points_for), as `pdrig report --case`.
  SessionReports(const Acquisition& acq, Logger& log, config::AnalysisConfig analysis, const SimTwin* twin = nullptr);

  /// The file `name` names in the recording folder; empty = the current session file.
  /// Throws RequestError (400 bad name, 404 missing); the caller logs it.
  std::filesystem::path resolve(const std::string& name) const;
  /// HTML of the report of `name` (see resolve). Throws RequestError: 409 when the
  /// session holds no runs yet or cannot be analysed.
  std::string render(const std::string& name) const;
  /// The .h5 files of the recording folder, newest first: name, size, modification
  /// time, whether it is the file being recorded, and the report's URL.
  nlohmann::json list() const;

 private:
  const Acquisition& acq_;
  Logger& log_;
  config::AnalysisConfig analysis_;
  const SimTwin* twin_;
};

/// Decodes %XX and '+' in a URL query value; a malformed escape throws RequestError 400.
std::string url_decode(const std::string& text);

}  // namespace pdrig::app::server
