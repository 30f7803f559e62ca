#pragma once
// Simulated sessions: the PointResults of a case written in the recording format of
// measured sessions (docs/recording-format.md, source = simulated), one run per point,
// with the damper figures of each run in /simulation/run_NNNN (docs/sim-case.md), and
// read back (a sweep's point store and its merge). The file appears atomically: it is
// written under a hidden name beside the target and renamed when complete, so an
// interrupted sim or sweep never leaves a half-written session or point.
#include <filesystem>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "sim/case/sim_case.hpp"

namespace pdrig::app {

/// The case options of pdrig sim and sweep: --config, --set, --speed-rpm, --fill.
void add_case_options(boost::program_options::options_description& opts);

/// A case loaded from those options (with its --set overrides), and the points the
/// command line asks for (the case's runs unless --speed-rpm / --fill replace them),
/// validated. Throws ConfigError.
struct CasePoints {
  sim::SimCase c;
  std::vector<double> speeds_rpm, filling_rates;
};
CasePoints case_points_from(const boost::program_options::variables_map& vm);

/// `producer` names the command in the session description ("pdrig sim", "pdrig sweep").
void write_sim_session(const std::filesystem::path& target, const sim::SimCase& c,
                       const std::vector<sim::PointResult>& points, const std::string& producer);

/// The points of a simulated session, in run order. `case_digest` (when not null)
/// receives the digest of the case text the session was simulated from.
std::vector<sim::PointResult> read_sim_session(const std::filesystem::path& file, std::string* case_digest = nullptr);

/// Hex digest (FNV-1a 64) of a case's text: the point store of a sweep keys on it.
std::string case_digest(const std::string& text);

/// Prints one line per finished point: what was simulated and where the time went.
void print_point_summary(const sim::PointResult& r);

/// Run label of a point, e.g. "300rpm-88%".
std::string point_label(double speed_rpm, double filling_rate);

}  // namespace pdrig::app
