// pdrig report: the HTML report of a session (optionally against a simulated session),
// with its numbers as JSON and CSV and each figure as SVG (compare/report.hpp).
#include <cstdio>
#include <tuple>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "compare/report.hpp"

namespace pdrig::app {

int run_report(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig report SESSION.h5 [--sim SIM.h5 [--uncalibrated-sim SIM0.h5]] --out DIR [options]\n\n"
      "Writes DIR/report.html: one self-contained page (inline SVG, no network needed, prints\n"
      "to PDF from the browser) with spectra per speed (with and without particles; measured\n"
      "dashed, simulated solid; mesh harmonics marked), RMS against filling rate, the tables\n"
      "and the provenance; plus report.json, CSV tables and figures/*.svg (docs/report.md).\n"
      "Example:\n"
      "  pdrig report recordings/synthetic-bench-session.h5 --sim sim.h5 --out out/report";
  po::options_description opts;
  opts.add_options()
    ("session", po::value<std::vector<std::string>>()->multitoken(), "SESSION.h5 (the measured session)")
    ("sim", po::value<std::string>(), "simulated session to compare with")
    ("uncalibrated-sim", po::value<std::string>(),
     "with --sim from a calibrated case (pdrig calibrate): the simulation before calibration; adds before/after "
     "spectra per speed")
    ("out,o", po::value<std::string>(), "output folder (created if missing)")
    ("axis", po::value<std::string>()->default_value("x"), "axis whose spectra are drawn")
    ("max-hz", po::value<double>(), "upper frequency of the spectrum figures [Hz] (default: Nyquist)")
    ("range-db", po::value<double>()->default_value(80.0), "spectrum figures span this far below the highest peak [dB]")
    ("band", po::value<std::string>(), "comparison band LO:HI [Hz] (default 10 Hz to the common Nyquist)")
    ("title", po::value<std::string>(), "report title")
    ("quiet,q", po::bool_switch(), "no progress output");
  opts.add(analysis_options(false));
  po::positional_options_description pos;
  pos.add("session", -1);
  auto vm = parse(argc, argv, usage, opts, pos);
  if (!vm) return 0;
  if (!vm->count("session") || (*vm)["session"].as<std::vector<std::string>>().size() != 1)
    throw config::ConfigError("expected one SESSION.h5 (see pdrig report --help)");
  if (!vm->count("out")) throw config::ConfigError("--out DIR is required");

  const config::AnalysisConfig cfg = analysis_config_from(*vm, false);

  compare::ReportOptions o;
  o.axis = (*vm)["axis"].as<std::string>();
  if (vm->count("max-hz")) {
    o.spectrum_max_hz = (*vm)["max-hz"].as<double>();
    if (!(o.spectrum_max_hz > 0)) throw config::ConfigError("--max-hz " + std::to_string(o.spectrum_max_hz) + ": must be > 0");
  }
  o.spectrum_range_db = (*vm)["range-db"].as<double>();
  if (vm->count("title")) o.title = (*vm)["title"].as<std::string>();
  o.compare.mesh_harmonics = cfg.mesh_harmonics;
  if (vm->count("band")) std::tie(o.compare.band_low_hz, o.compare.band_high_hz) = band_hz((*vm)["band"].as<std::string>(), "--band");

  const std::string session = (*vm)["session"].as<std::vector<std::string>>()[0];
  std::optional<std::filesystem::path> sim;
  if (vm->count("sim")) sim = (*vm)["sim"].as<std::string>();
  if (vm->count("uncalibrated-sim")) {
    if (!sim) throw config::ConfigError("--uncalibrated-sim needs --sim (the simulation of the calibrated case)");
    o.uncalibrated_sim = (*vm)["uncalibrated-sim"].as<std::string>();
  }
  Progress progress(!(*vm)["quiet"].as<bool>());
  const auto html = compare::write_report(session, sim, (*vm)["out"].as<std::string>(), cfg, o,
                                          [&](std::size_t i, std::size_t n, const std::string& label) {
                                            progress.update("analysing run " + std::to_string(i) + "/" +
                                                            std::to_string(n) + ": " + label);
                                          });
  progress.done();
  std::printf("wrote report %s\n", html.c_str());
  return 0;
}

const Registration register_report{{"report", "HTML report of a session (optionally against a simulation)", &run_report}};

}  // namespace pdrig::app
