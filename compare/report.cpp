#include "compare/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "compare/compare_output.hpp"
#include "config/version.hpp"
#include "daq/analysis_output.hpp"
#include "daq/recording_writer.hpp"

namespace pdrig::compare {

using nlohmann::json;

namespace {

using daq::same_fill_tolerance;
using daq::same_speed_tolerance_rpm;
// The paired-runs note in comparison_tables() states these values.
static_assert(same_speed_tolerance_rpm == 0.5 && same_fill_tolerance == 1e-6);
constexpr std::size_t npos = static_cast<std::size_t>(-1);

// Measured blue (no particles: green), simulated red (no particles: ochre).
const char* color_measured = "#1f4e9c";
const char* color_measured_0 = "#1e8449";
const char* color_simulated = "#c0392b";
const char* color_simulated_0 = "#b9770e";

std::string esc(std::string_view s) { return svg::escape_xml(s); }

std::string fmt(double v, const char* f = "%.4g") {
  if (!std::isfinite(v)) return "&ndash;";
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
std::string fmt(const std::optional<double>& v, const char* f = "%.4g") { return v ? fmt(*v, f) : "&ndash;"; }

std::string plain(double v, const char* f = "%g") {
  if (!std::isfinite(v)) return "n/a";
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string fill_text(double phi) { return std::isnan(phi) ? "n/a" : plain(phi * 100.0) + " %"; }
std::string speed_text(double rpm) { return plain(rpm) + " rpm"; }
std::string speed_tag(double rpm) { return plain(rpm, "%.0f") + "rpm"; }

bool near_speed(double a, double b) { return std::abs(a - b) <= same_speed_tolerance_rpm; }

std::size_t find_run(const SessionAnalysis& s, double rpm, double fill) {
  for (std::size_t i = 0; i < s.runs.size(); ++i)
    if (near_speed(s.runs[i].run.speed_rpm, rpm) && std::abs(s.runs[i].run.filling_rate - fill) <= same_fill_tolerance) return i;
  return npos;
}

const daq::StudyBest* best_at(const daq::StudyTable& t, double rpm) {
  for (const auto& b : t.best)
    if (near_speed(b.speed_rpm, rpm)) return &b;
  return nullptr;
}

/// Column of the speed in a table nearest to rpm (npos when the table has no finite speed).
std::size_t nearest_column(const daq::StudyTable& t, double rpm) {
  std::size_t best = npos;
  for (std::size_t c = 0; c < t.speeds_rpm.size(); ++c) {
    if (!std::isfinite(t.speeds_rpm[c])) continue;
    if (best == npos || std::abs(t.speeds_rpm[c] - rpm) < std::abs(t.speeds_rpm[best] - rpm)) best = c;
  }
  return best;
}

std::size_t axis_of(const daq::RunResult& r, const std::string& axis) {
  for (std::size_t a = 0; a < r.axes.size(); ++a)
    if (r.axes[a].axis == axis) return a;
  return npos;
}

struct SpectrumFigure {
  svg::Plot plot;
  double peak = 0;
};

void add_spectrum(SpectrumFigure& f, const std::string& name, const daq::RunResult& r, const std::string& axis,
                  svg::Stroke stroke, const std::string& color, double max_hz) {
  const std::size_t a = axis_of(r, axis);
  if (a == npos) return;
  svg::Series s;
  s.name = name;
  s.stroke = stroke;
  s.color = color;
  s.width = stroke == svg::Stroke::dashed ? 1.6 : 1.2;
  const auto& fr = r.amplitude.frequency_hz;
  const auto& am = r.amplitude.amplitude[a];
  for (std::size_t k = 0; k < fr.size() && fr[k] <= max_hz; ++k) {
    s.x.push_back(fr[k]);
    s.y.push_back(am[k]);
    if (fr[k] > 0) f.peak = std::max(f.peak, am[k]);
  }
  f.plot.series.push_back(std::move(s));
}

SpectrumFigure spectrum_figure(const std::string& id, const std::string& title, const daq::RunResult& ref,
                               double max_hz, int harmonics) {
  SpectrumFigure f;
  f.plot.id = id;
  f.plot.title = title;
  f.plot.x = {"frequency", "Hz", svg::Scale::linear, 0, max_hz};
  f.plot.y = {"amplitude", ref.unit, svg::Scale::log};
  if (ref.gear)
    for (int k = 1; k <= harmonics; ++k)
      if (k * ref.gear->mesh_hz <= max_hz)
        f.plot.markers.push_back({k * ref.gear->mesh_hz, std::to_string(k) + "x GMF"});
  return f;
}

Figure finish(SpectrumFigure&& f, const std::string& caption, double range_db) {
  if (f.peak > 0) f.plot.y.min = f.peak * std::pow(10.0, -range_db / 20.0);
  Figure out;
  out.name = f.plot.id;
  out.caption = caption;
  out.plot = std::move(f.plot);
  out.svg = svg::render(out.plot);
  return out;
}

Figure finish(svg::Plot&& p, const std::string& caption) {
  Figure out;
  out.name = p.id;
  out.caption = caption;
  out.plot = std::move(p);
  out.svg = svg::render(out.plot);
  return out;
}

std::string rms_error_text(double s, double m) {
  return std::isfinite(s) && m > 0 ? plain(100 * (s - m) / m, "%+.1f") + " %" : "n/a";
}

/// No-particle spectra at one speed before and after calibration (docs/calibrate.md).
Figure calibration_figure(const daq::RunResult& m0, const SessionAnalysis& before, const SessionAnalysis& after,
                          double rpm, const std::string& axis, double max_hz, int harmonics, double range_db) {
  SpectrumFigure f = spectrum_figure("spectra-" + speed_tag(rpm) + "-calibration",
                                     "Calibration: spectra without particles before and after, " + speed_text(rpm) +
                                         ", axis " + axis,
                                     m0, max_hz, harmonics);
  add_spectrum(f, "measured 0 %", m0, axis, svg::Stroke::dashed, color_measured, max_hz);
  std::string caption = "No-particle run at " + speed_text(rpm) + ": measured dashed; the simulation";
  const char* names[] = {"before calibration", "after calibration"};
  const SessionAnalysis* sides[] = {&before, &after};
  for (int k = 0; k < 2; ++k) {
    const std::size_t i = find_run(*sides[k], rpm, 0.0);
    if (i == npos) {
      caption += std::string(k ? "; " : " ") + names[k] + ": no run at this speed";
      continue;
    }
    const daq::RunResult& r = sides[k]->runs[i];
    add_spectrum(f, std::string("simulated 0 % ") + names[k], r, axis, svg::Stroke::solid,
                 k ? color_simulated : color_simulated_0, max_hz);
    const std::size_t am = axis_of(m0, axis), as = axis_of(r, axis);
    caption += std::string(k ? "; " : " ") + names[k] + " (" + sides[k]->path.filename().string() +
               "): vector RMS error " + rms_error_text(r.vector_rms, m0.vector_rms) + ", " + axis + " RMS error " +
               (am != npos && as != npos ? rms_error_text(r.axes[as].stats.rms, m0.axes[am].stats.rms) : "n/a");
  }
  return finish(std::move(f), caption + ".", range_db);
}

double max_frequency(const SessionAnalysis& m, const SessionAnalysis* s, const ReportOptions& o) {
  double nyq = INFINITY;
  for (const auto& r : m.runs) nyq = std::min(nyq, r.sample_rate_hz / 2);
  if (s)
    for (const auto& r : s->runs) nyq = std::min(nyq, r.sample_rate_hz / 2);
  return o.spectrum_max_hz > 0 ? std::min(o.spectrum_max_hz, nyq) : nyq;
}

// ---- HTML pieces -------------------------------------------------------------

const char* css = R"css(
body { font-family: "DejaVu Sans", Arial, sans-serif; color: #111; margin: 24px auto; max-width: 1100px; padding: 0 16px; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.3em; border-bottom: 1px solid #999; padding-bottom: 2px; margin-top: 1.6em; }
h3 { font-size: 1.1em; margin-top: 1.2em; }
.subtitle { color: #444; margin-top: 0; }
.banner { border: 2px solid #b9770e; background: #fdf2e0; padding: 8px 12px; margin: 10px 0; }
nav ul { columns: 2; }
table { border-collapse: collapse; margin: 8px 0 16px 0; font-size: 0.88em; }
th, td { border: 1px solid #aaa; padding: 2px 6px; text-align: right; }
th { background: #eee; }
td.text, th.text { text-align: left; }
td.best { font-weight: bold; background: #e6eefc; }
figure { margin: 12px 0 24px 0; break-inside: avoid; page-break-inside: avoid; }
figure svg { width: 100%; height: auto; max-width: 820px; display: block; }
figcaption { font-size: 0.9em; color: #333; max-width: 820px; }
pre { background: #f6f6f6; border: 1px solid #ddd; padding: 6px; font-size: 0.85em; white-space: pre-wrap; }
.note { color: #444; font-size: 0.9em; }
@page { size: A4; margin: 14mm; }
@media print {
  body { margin: 0; max-width: none; font-size: 10pt; }
  nav { display: none; }
  h2 { break-after: avoid; page-break-after: avoid; }
  table { break-inside: auto; }
  tr { break-inside: avoid; }
  .banner { background: none; }
}
)css";

struct Html {
  std::string s;
  Html& operator<<(std::string_view t) {
    s += t;
    return *this;
  }
};

void study_table_html(Html& h, const daq::StudyTable& t, const std::string& caption) {
  h << "<table class=\"study-table\"><caption>" << esc(caption) << "</caption><tr><th class=\"text\">filling rate</th>";
  for (double sp : t.speeds_rpm) h << "<th>" << esc(speed_text(sp)) << "</th>";
  h << "</tr>\n";
  for (std::size_t r = 0; r < t.filling_rates.size(); ++r) {
    h << "<tr><td class=\"text\">" << esc(fill_text(t.filling_rates[r])) << "</td>";
    for (std::size_t c = 0; c < t.speeds_rpm.size(); ++c) {
      const daq::StudyBest* b = best_at(t, t.speeds_rpm[c]);
      const bool best = b && std::abs(b->filling_rate - t.filling_rates[r]) <= same_fill_tolerance;
      h << (best ? "<td class=\"best\">" : "<td>") << fmt(t.cells[r][c]) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
}

void metadata_table(Html& h, const SessionAnalysis& s, const std::string& role) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(s.path, ec);
  h << "<table class=\"provenance\"><caption>" << esc(role) << " session</caption>";
  auto row = [&](const std::string& k, const std::string& v) {
    h << "<tr><th class=\"text\">" << esc(k) << "</th><td class=\"text\">" << esc(v) << "</td></tr>\n";
  };
  row("file", s.path.string());
  if (!ec) row("file size", std::to_string(size) + " bytes");
  row("session_id", s.info.session_id);
  row("source", s.info.source);
  row("synthetic", s.info.synthetic ? "1 (bench emulator output, not real bench data)" : "0");
  row("description", s.info.description);
  row("written by", s.info.software_version);
  row("rig", s.info.rig.name + ", teeth " + std::to_string(s.info.rig.driver_teeth) + " / " +
                 std::to_string(s.info.rig.driven_teeth));
  for (const auto& sn : s.info.sensors)
    row("sensor " + sn.id, sn.location + "; " + plain(sn.sample_rate_hz) + " Hz; unit " + sn.unit + "; axes " +
                               [&] {
                                 std::string a;
                                 for (const auto& x : sn.axes) a += (a.empty() ? "" : ",") + x;
                                 return a;
                               }());
  row("runs", std::to_string(s.runs.size()));
  for (const auto& k : s.skipped) row("skipped run " + k.label, k.reason);
  h << "</table>\n";
  if (!s.metadata.empty()) {
    h << "<table class=\"provenance\"><caption>" << esc(role)
      << " file metadata (every root attribute" << (role == "simulated" ? " and /simulation attribute" : "")
      << ")</caption>";
    for (const auto& [k, v] : s.metadata) row(k, v);
    h << "</table>\n";
  }
}

void runs_table(Html& h, const SessionAnalysis& s, const std::string& role) {
  std::vector<std::string> axes;
  if (!s.runs.empty())
    for (const auto& a : s.runs[0].axes) axes.push_back(a.axis);
  h << "<table class=\"runs\"><caption>" << esc(role) << " runs (RMS in " << esc(s.runs.empty() ? "" : s.runs[0].unit)
    << ")</caption><tr><th class=\"text\">run</th><th>speed [rpm]</th><th>filling rate [%]</th><th>duration [s]</th>"
       "<th>vector RMS</th>";
  for (const auto& a : axes) h << "<th>" << esc(a) << " RMS</th>";
  h << "<th>gaps</th></tr>\n";
  for (const auto& r : s.runs) {
    h << "<tr><td class=\"text\">" << esc(r.run.label) << "</td><td>" << fmt(r.run.speed_rpm, "%g") << "</td><td>"
      << fmt(r.run.filling_rate * 100, "%g") << "</td><td>" << fmt(r.duration_s, "%.3g") << "</td><td>"
      << fmt(r.vector_rms) << "</td>";
    for (const auto& a : axes) {
      const std::size_t i = axis_of(r, a);
      h << "<td>" << (i == npos ? "&ndash;" : fmt(r.axes[i].stats.rms)) << "</td>";
    }
    h << "<td>" << std::to_string(r.gaps) << "</td></tr>\n";
  }
  h << "</table>\n";
}

void comparison_tables(Html& h, const Comparison& c, const SessionAnalysis& m, const SessionAnalysis& s) {
  h << "<h3 id=\"pairs\">Paired runs</h3>\n<p class=\"note\">Each simulated run is paired with the measured run at "
       "the nearest speed and, at that speed, the nearest filling rate; <em>exact</em> = same point (0.5 rpm, "
       "1e-6), <em>nearest</em> states the difference. Spectral metrics over "
    << fmt(c.options.band_low_hz, "%g") << " Hz to "
    << (std::isfinite(c.options.band_high_hz) ? fmt(c.options.band_high_hz, "%g") + " Hz" : std::string("the common Nyquist frequency"))
    << " on the common grid.</p>\n";
  h << "<table class=\"pairs\"><tr><th class=\"text\">measured run</th><th class=\"text\">simulated run</th>"
       "<th class=\"text\">match</th><th>&Delta;speed [rpm]</th><th>&Delta;filling rate [%]</th><th>grid [Hz]</th>"
       "<th>vector RMS measured</th><th>vector RMS simulated</th><th>error [%]</th><th>level [dB]</th></tr>\n";
  for (const auto& p : c.pairs)
    h << "<tr><td class=\"text\">" << esc(m.runs[p.measured].run.label) << "</td><td class=\"text\">"
      << esc(s.runs[p.simulated].run.label) << "</td><td class=\"text\">" << match_name(p.match) << "</td><td>"
      << fmt(p.speed_difference_rpm, "%.3g") << "</td><td>" << fmt(p.filling_rate_difference * 100, "%.3g")
      << "</td><td>" << fmt(p.common_bin_width_hz, "%.3g") << "</td><td>" << fmt(p.vector_rms_measured) << "</td><td>"
      << fmt(p.vector_rms_simulated) << "</td><td>" << fmt(p.vector_rms_error_percent, "%.2f") << "</td><td>"
      << fmt(p.vector_level_difference_db, "%.2f") << "</td></tr>\n";
  h << "</table>\n";
  if (!c.unpaired_measured.empty()) {
    h << "<p class=\"note\">Measured runs without a simulated partner: ";
    for (std::size_t i = 0; i < c.unpaired_measured.size(); ++i)
      h << (i ? ", " : "") << esc(m.runs[c.unpaired_measured[i]].run.label);
    h << ".</p>\n";
  }
  if (!c.dropped_simulated.empty()) {
    h << "<p class=\"note\">Simulated runs without an exact measured partner (dropped): ";
    for (std::size_t i = 0; i < c.dropped_simulated.size(); ++i)
      h << (i ? ", " : "") << esc(s.runs[c.dropped_simulated[i]].run.label);
    h << ".</p>\n";
  }

  h << "<h3 id=\"axis-metrics\">Metrics per pair and axis</h3>\n<table class=\"axis-metrics\"><tr>"
       "<th class=\"text\">measured run</th><th class=\"text\">axis</th><th>RMS measured</th><th>RMS simulated</th>"
       "<th>RMS error [%]</th><th>level [dB]</th><th>log-spectrum correlation</th><th>spectrum offset [dB]</th>"
       "<th>FRAC</th></tr>\n";
  for (const auto& p : c.pairs)
    for (const auto& a : p.axes)
      h << "<tr><td class=\"text\">" << esc(m.runs[p.measured].run.label) << "</td><td class=\"text\">" << esc(a.axis)
        << "</td><td>" << fmt(a.rms_measured) << "</td><td>" << fmt(a.rms_simulated) << "</td><td>"
        << fmt(a.rms_error_percent, "%.2f") << "</td><td>" << fmt(a.level_difference_db, "%.2f") << "</td><td>"
        << fmt(a.log_spectrum_correlation, "%.4f") << "</td><td>" << fmt(a.spectrum_offset_db, "%.2f") << "</td><td>"
        << fmt(a.frac, "%.4f") << "</td></tr>\n";
  h << "</table>\n";

  h << "<h3 id=\"harmonics\">Peaks at the mesh harmonics</h3>\n<table class=\"harmonics\"><tr>"
       "<th class=\"text\">measured run</th><th class=\"text\">axis</th><th>k</th><th>f measured [Hz]</th>"
       "<th>f simulated [Hz]</th><th>&Delta;f [Hz]</th><th>amplitude measured</th><th>amplitude simulated</th>"
       "<th>amplitude error [%]</th></tr>\n";
  for (const auto& p : c.pairs)
    for (const auto& a : p.axes)
      for (const auto& hc : a.harmonics)
        h << "<tr><td class=\"text\">" << esc(m.runs[p.measured].run.label) << "</td><td class=\"text\">"
          << esc(a.axis) << "</td><td>" << std::to_string(hc.harmonic) << "</td><td>"
          << (hc.measured ? fmt(hc.measured->frequency_hz, "%.2f") : "&ndash;") << "</td><td>"
          << (hc.simulated ? fmt(hc.simulated->frequency_hz, "%.2f") : "&ndash;") << "</td><td>"
          << fmt(hc.frequency_error_hz, "%.3f") << "</td><td>"
          << (hc.measured ? fmt(hc.measured->amplitude) : "&ndash;") << "</td><td>"
          << (hc.simulated ? fmt(hc.simulated->amplitude) : "&ndash;") << "</td><td>"
          << fmt(hc.amplitude_error_percent, "%.2f") << "</td></tr>\n";
  h << "</table>\n";
}

json figure_json(const Figure& f) {
  json series = json::array();
  for (const auto& s : f.plot.series)
    series.push_back({{"name", s.name},
                      {"stroke", s.stroke == svg::Stroke::solid ? "solid" : s.stroke == svg::Stroke::dashed ? "dashed" : "dotted"},
                      {"points", s.x.size()}});
  json markers = json::array();
  for (const auto& m : f.plot.markers) markers.push_back({{"x", m.x}, {"label", m.label}});
  auto axis = [](const svg::Axis& a) {
    return json{{"label", a.label}, {"unit", a.unit}, {"scale", a.scale == svg::Scale::log ? "log" : "linear"}};
  };
  return {{"name", f.name},       {"file", "figures/" + f.name + ".svg"}, {"data", "figures/" + f.name + ".csv"},
          {"title", f.plot.title}, {"caption", f.caption},                {"x_axis", axis(f.plot.x)},
          {"y_axis", axis(f.plot.y)}, {"series", series},                 {"markers", markers}};
}

json session_block(const SessionAnalysis& s) {
  json j = session_json(s);
  const json doc = daq::analysis_document(s.runs, s.table, s.analysis, s.skipped);
  j["analysis_runs"] = doc["runs"];
  j["skipped_runs"] = doc["skipped_runs"];
  j["table"] = doc["table"];
  return j;
}

}  // namespace

Report build_report(const SessionAnalysis& m, const SessionAnalysis* s, const ReportOptions& o,
                    const SessionAnalysis* u) {
  if (m.runs.empty()) throw config::ConfigError(m.path.string() + ": the session holds no runs");
  if (axis_of(m.runs[0], o.axis) == npos)
    throw config::ConfigError("report axis " + o.axis + ": " + m.path.string() + " has no such axis");
  if (!(o.spectrum_range_db > 0))
    throw config::ConfigError("spectrum range " + std::to_string(o.spectrum_range_db) + " dB: must be > 0");
  Report rep;
  rep.title = o.title.empty() ? "pdrig report: " + m.info.session_id : o.title;
  if (s) rep.comparison = compare_sessions(m, *s, o.compare);
  const double max_hz = max_frequency(m, s, o);
  const int K = o.compare.mesh_harmonics;
  const std::string axis = o.axis;

  std::vector<double> speeds;
  for (double sp : m.table.speeds_rpm)
    if (std::isfinite(sp)) speeds.push_back(sp);

  for (double rpm : speeds) {
    const std::string tag = speed_tag(rpm);
    const daq::StudyBest* mb = best_at(m.table, rpm);
    const std::size_t m0 = find_run(m, rpm, 0.0);
    const std::size_t mbest = mb && std::isfinite(mb->filling_rate) ? find_run(m, rpm, mb->filling_rate) : npos;
    // Simulated side: the nearest simulated speed column.
    std::size_t s0 = npos, sbest = npos;
    double srpm = NAN;
    const daq::StudyBest* sb = nullptr;
    if (s) {
      const std::size_t c = nearest_column(s->table, rpm);
      if (c != npos) {
        srpm = s->table.speeds_rpm[c];
        sb = best_at(s->table, srpm);
        s0 = find_run(*s, srpm, 0.0);
        sbest = sb && std::isfinite(sb->filling_rate) ? find_run(*s, srpm, sb->filling_rate) : npos;
      }
    }
    const std::string sim_at = s && std::isfinite(srpm) && !near_speed(srpm, rpm) ? " at " + speed_text(srpm) : "";
    const daq::RunResult& ref = m.runs[m0 != npos ? m0 : mbest != npos ? mbest : 0];

    // With and without particles.
    if (m0 != npos || mbest != npos) {
      SpectrumFigure f = spectrum_figure("spectra-" + tag + "-particles",
                                         "Spectra with and without particles, " + speed_text(rpm) + ", axis " + axis,
                                         ref, max_hz, K);
      if (m0 != npos) add_spectrum(f, "measured 0 %", m.runs[m0], axis, svg::Stroke::dashed, color_measured_0, max_hz);
      if (mbest != npos)
        add_spectrum(f, "measured " + fill_text(mb->filling_rate) + " (best)", m.runs[mbest], axis, svg::Stroke::dashed,
                     color_measured, max_hz);
      if (s0 != npos) add_spectrum(f, "simulated 0 %" + sim_at, s->runs[s0], axis, svg::Stroke::solid, color_simulated_0, max_hz);
      if (sbest != npos)
        add_spectrum(f, "simulated " + fill_text(sb->filling_rate) + " (best)" + sim_at, s->runs[sbest], axis,
                     svg::Stroke::solid, color_simulated, max_hz);
      rep.figures.push_back(finish(std::move(f),
                                   "Amplitude spectra (peak amplitude per bin, Welch) of the run without particles and "
                                   "of the best filling rate at " + speed_text(rpm) +
                                       (s ? ": measured dashed, simulated solid." : ", measured (dashed).") +
                                       " Dotted vertical lines: gear-mesh harmonics.",
                                   o.spectrum_range_db));
    }
    if (s && m0 != npos) {
      SpectrumFigure f = spectrum_figure("spectra-" + tag + "-no-particles",
                                         "Measured and simulated spectra without particles, " + speed_text(rpm) +
                                             ", axis " + axis,
                                         m.runs[m0], max_hz, K);
      add_spectrum(f, "measured 0 %", m.runs[m0], axis, svg::Stroke::dashed, color_measured, max_hz);
      if (s0 != npos) add_spectrum(f, "simulated 0 %" + sim_at, s->runs[s0], axis, svg::Stroke::solid, color_simulated, max_hz);
      rep.figures.push_back(finish(std::move(f),
                                   "No-particle run at " + speed_text(rpm) + ": measured dashed, simulated solid" +
                                       (s0 == npos ? " (no simulated run without particles)." : "."),
                                   o.spectrum_range_db));
    }
    if (s && u && m0 != npos)
      rep.figures.push_back(calibration_figure(m.runs[m0], *u, *s, rpm, axis, max_hz, K, o.spectrum_range_db));
    if (s && mbest != npos) {
      // The simulated run paired with the measured best run.
      std::size_t sp = npos;
      for (const auto& p : rep.comparison->pairs)
        if (p.measured == mbest && (sp == npos || p.match == Match::exact)) sp = p.simulated;
      SpectrumFigure f = spectrum_figure("spectra-" + tag + "-best-fill",
                                         "Measured and simulated spectra at the best filling rate, " + speed_text(rpm) +
                                             ", axis " + axis,
                                         m.runs[mbest], max_hz, K);
      add_spectrum(f, "measured " + fill_text(mb->filling_rate), m.runs[mbest], axis, svg::Stroke::dashed,
                   color_measured, max_hz);
      if (sp != npos)
        add_spectrum(f,
                     "simulated " + fill_text(s->runs[sp].run.filling_rate) +
                         (near_speed(s->runs[sp].run.speed_rpm, rpm) ? "" : " at " + speed_text(s->runs[sp].run.speed_rpm)),
                     s->runs[sp], axis, svg::Stroke::solid, color_simulated, max_hz);
      rep.figures.push_back(finish(std::move(f),
                                   "Measured best filling rate at " + speed_text(rpm) +
                                       " (dashed) and the simulated run paired with it (solid)" +
                                       (sp == npos ? "; no simulated run is paired with it." : "."),
                                   o.spectrum_range_db));
    }

    // Table metric against filling rate.
    svg::Plot p;
    p.id = "rms-" + tag;
    p.title = m.table.metric + " against filling rate, " + speed_text(rpm);
    p.x = {"filling rate", "%", svg::Scale::linear, 0, 100};
    p.y = {m.table.metric, m.table.unit, svg::Scale::linear, 0};
    auto column_series = [&](const daq::StudyTable& t, std::size_t c, const std::string& name, svg::Stroke st,
                             const std::string& color, svg::Dot dot) {
      svg::Series se;
      se.name = name;
      se.stroke = st;
      se.color = color;
      se.dot = dot;
      se.width = 1.6;
      for (std::size_t r = 0; r < t.filling_rates.size(); ++r)
        if (std::isfinite(t.filling_rates[r]) && t.cells[r][c]) {
          se.x.push_back(t.filling_rates[r] * 100);
          se.y.push_back(*t.cells[r][c]);
        }
      p.series.push_back(std::move(se));
    };
    column_series(m.table, nearest_column(m.table, rpm), "measured", svg::Stroke::dashed, color_measured, svg::Dot::circle);
    if (s && std::isfinite(srpm))
      column_series(s->table, nearest_column(s->table, rpm), "simulated" + sim_at, svg::Stroke::solid, color_simulated,
                    svg::Dot::square);
    rep.figures.push_back(finish(std::move(p), "The table metric (" + m.table.metric + ") of every run at " +
                                                   speed_text(rpm) + " against its filling rate" +
                                                   (s ? ": measured dashed with circles, simulated solid with squares." : ".")));
  }

  // ---- JSON ----
  json figs = json::array();
  for (const auto& f : rep.figures) figs.push_back(figure_json(f));
  rep.json = {{"pdrig_report_version", 1},
              {"software_version", config::software_version},
              {"created_utc", daq::format_utc(daq::utc_now_ns())},
              {"title", rep.title},
              {"analysis", daq::to_json(m.analysis)},
              {"report_options",
               {{"axis", o.axis}, {"spectrum_max_hz", max_hz}, {"spectrum_range_db", o.spectrum_range_db}}},
              {"measured", session_block(m)},
              {"simulated", s ? session_block(*s) : json(nullptr)},
              {"uncalibrated", u ? session_block(*u) : json(nullptr)},
              {"comparison", s ? to_json(*rep.comparison, m, *s) : json(nullptr)},
              {"figures", figs}};

  // ---- HTML ----
  Html h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << esc(rep.title)
    << "</title>\n<meta name=\"generator\" content=\"" << esc(config::software_version) << "\">\n<style>" << css
    << "</style>\n</head>\n<body>\n";
  h << "<header><h1>" << esc(rep.title) << "</h1>\n<p class=\"subtitle\">Session <strong>" << esc(m.path.filename().string())
    << "</strong>" << (s ? " against simulated <strong>" + esc(s->path.filename().string()) + "</strong>" : "")
    << ". Written " << esc(rep.json["created_utc"].get<std::string>()) << " by " << esc(config::software_version)
    << ".</p></header>\n";
  if (m.info.synthetic)
    h << "<div class=\"banner\" id=\"synthetic-measured\"><strong>Synthetic data.</strong> The session "
      << esc(m.path.filename().string())
      << " is marked synthetic = 1: it was made by the pdrig bench emulator, not measured on the bench.</div>\n";
  if (s && s->info.synthetic)
    h << "<div class=\"banner\" id=\"synthetic-simulated\"><strong>Stand-in simulation.</strong> The simulated session "
      << esc(s->path.filename().string())
      << " is marked synthetic = 1: it is an emulator-made stand-in, not output of the pdrig simulator.</div>\n";
  if (s && s->info.source != "simulated")
    h << "<div class=\"banner\">The session given as simulated says source = " << esc(s->info.source) << ".</div>\n";
  if (m.info.source != "measured")
    h << "<div class=\"banner\">The session given as measured says source = " << esc(m.info.source) << ".</div>\n";

  h << "<nav><h2>Contents</h2><ul><li><a href=\"#summary\">Best filling rate per speed</a></li>"
       "<li><a href=\"#spectra\">Spectra</a></li><li><a href=\"#rms\">RMS against filling rate</a></li>"
       "<li><a href=\"#tables\">Tables</a></li><li><a href=\"#provenance\">Provenance</a></li></ul></nav>\n";

  // Summary.
  h << "<section id=\"summary\"><h2>Best filling rate per speed</h2>\n<p class=\"note\">Lowest " << esc(m.table.metric)
    << " [" << esc(m.table.unit) << "] per speed; reduction = 20 log10(no-particle value / best value).</p>\n";
  h << "<table class=\"best\"><tr><th>speed [rpm]</th><th>best filling rate measured [%]</th><th>value</th>"
       "<th>no particles</th><th>reduction measured [dB]</th>";
  if (s)
    h << "<th>simulated speed [rpm]</th><th>best filling rate simulated [%]</th><th>value</th><th>no particles</th>"
         "<th>reduction simulated [dB]</th><th>&Delta;best fill [%]</th><th>&Delta;reduction [dB]</th>";
  h << "</tr>\n";
  for (const auto& b : m.table.best) {
    h << "<tr><td>" << fmt(b.speed_rpm, "%g") << "</td><td>" << fmt(b.filling_rate * 100, "%g") << "</td><td>"
      << fmt(b.value) << "</td><td>" << fmt(b.baseline) << "</td><td>" << fmt(b.reduction_db, "%.2f") << "</td>";
    if (s) {
      const SpeedComparison* sc = nullptr;
      for (const auto& x : rep.comparison->speeds)
        if (near_speed(x.speed_rpm_measured, b.speed_rpm)) sc = &x;
      if (sc)
        h << "<td>" << fmt(sc->speed_rpm_simulated, "%g") << "</td><td>" << fmt(sc->simulated.filling_rate * 100, "%g")
          << "</td><td>" << fmt(sc->simulated.value) << "</td><td>" << fmt(sc->simulated.baseline) << "</td><td>"
          << fmt(sc->simulated.reduction_db, "%.2f") << "</td><td>" << fmt(sc->best_filling_rate_difference * 100, "%.3g")
          << "</td><td>" << fmt(sc->reduction_db_difference, "%.2f") << "</td>";
      else
        h << "<td colspan=\"7\" class=\"text\">no simulated runs with particles near this speed</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n</section>\n";

  auto figure_html = [&](const Figure& f) {
    h << "<figure id=\"fig-" << esc(f.name) << "\">\n" << f.svg << "<figcaption><strong>" << esc(f.name) << ".</strong> "
      << esc(f.caption) << " Also as <a href=\"figures/" << esc(f.name) << ".svg\">SVG</a> and <a href=\"figures/"
      << esc(f.name) << ".csv\">CSV</a>.</figcaption>\n</figure>\n";
  };
  h << "<section id=\"spectra\"><h2>Spectra</h2>\n";
  for (const auto& f : rep.figures)
    if (f.name.rfind("spectra-", 0) == 0) figure_html(f);
  h << "</section>\n<section id=\"rms\"><h2>RMS against filling rate</h2>\n";
  for (const auto& f : rep.figures)
    if (f.name.rfind("rms-", 0) == 0) figure_html(f);
  h << "</section>\n";

  h << "<section id=\"tables\"><h2>Tables</h2>\n";
  study_table_html(h, m.table, "measured: " + m.table.metric + " [" + m.table.unit +
                                   "] by filling rate (rows) and speed (columns); best per speed in bold");
  if (s)
    study_table_html(h, s->table, "simulated: " + s->table.metric + " [" + s->table.unit +
                                      "] by filling rate (rows) and speed (columns); best per speed in bold");
  if (s) comparison_tables(h, *rep.comparison, m, *s);
  h << "<h3 id=\"runs\">Runs</h3>\n";
  runs_table(h, m, "measured");
  if (s) runs_table(h, *s, "simulated");
  h << "</section>\n";

  h << "<section id=\"provenance\"><h2>Provenance</h2>\n<p>Written by " << esc(config::software_version) << " on "
    << esc(rep.json["created_utc"].get<std::string>())
    << ". Every number shown is also in report.json and the CSV files next to this page.</p>\n";
  metadata_table(h, m, "measured");
  if (s) {
    h << "<h3 id=\"simulation-case\">Simulation case</h3>\n<p class=\"note\">As recorded in the simulated file: its "
         "description, root attributes and the attributes of its /simulation group, if any (case, model and "
         "assumptions).</p>\n";
    metadata_table(h, *s, "simulated");
  }
  h << "<h3>Analysis parameters</h3>\n<pre>" << esc(daq::to_json(m.analysis).dump(2)) << "</pre>\n";
  if (s) h << "<h3>Comparison options</h3>\n<pre>" << esc(to_json(o.compare).dump(2)) << "</pre>\n";
  h << "<h3>Report options</h3>\n<pre>" << esc(rep.json["report_options"].dump(2)) << "</pre>\n";
  h << "</section>\n</body>\n</html>\n";
  rep.html = std::move(h.s);
  return rep;
}

std::filesystem::path write_report_files(const Report& rep, const std::filesystem::path& out_dir,
                                         const SessionAnalysis& m, const SessionAnalysis* s) {
  namespace fs = std::filesystem;
  fs::create_directories(out_dir / "figures");
  auto open = [](const fs::path& p) {
    std::ofstream f(p, std::ios::binary);
    if (!f) throw daq::FormatError(p.string() + ": cannot write");
    return f;
  };
  for (const auto& f : rep.figures) {
    open(out_dir / "figures" / (f.name + ".svg")) << svg::xml_declaration << f.svg;
    auto csv = open(out_dir / "figures" / (f.name + ".csv"));
    auto title = [](const svg::Axis& a) { return a.unit.empty() ? a.label : a.label + " [" + a.unit + "]"; };
    csv << "series," << title(f.plot.x) << ',' << title(f.plot.y) << '\n';
    for (const auto& se : f.plot.series)
      for (std::size_t i = 0; i < se.x.size(); ++i)
        csv << '"' << se.name << "\"," << csv_number(se.x[i]) << ',' << csv_number(se.y[i]) << '\n';
  }
  open(out_dir / "report.json") << rep.json.dump(1) << '\n';
  {
    std::vector<daq::RunResult> all = m.runs;
    if (s) all.insert(all.end(), s->runs.begin(), s->runs.end());
    auto f = open(out_dir / "runs.csv");
    daq::write_csv(f, all);
  }
  {
    auto f = open(out_dir / "table.csv");
    f << "role,metric,unit,speed_rpm,filling_rate,value,runs\n";
    auto rows = [&](const SessionAnalysis& a, const char* role) {
      const auto& t = a.table;
      for (std::size_t r = 0; r < t.filling_rates.size(); ++r)
        for (std::size_t c = 0; c < t.speeds_rpm.size(); ++c)
          if (t.cells[r][c])
            f << role << ',' << t.metric << ',' << t.unit << ',' << csv_number(t.speeds_rpm[c]) << ','
              << csv_number(t.filling_rates[r]) << ',' << csv_number(*t.cells[r][c]) << ',' << t.runs[r][c] << '\n';
    };
    rows(m, "measured");
    if (s) rows(*s, "simulated");
  }
  {
    auto f = open(out_dir / "best.csv");
    f << "role,metric,unit,speed_rpm,best_filling_rate,value,baseline,reduction_db,reduction_percent\n";
    auto o = [](const std::optional<double>& v) { return v ? csv_number(*v) : std::string(); };
    auto rows = [&](const SessionAnalysis& a, const char* role) {
      for (const auto& b : a.table.best)
        f << role << ',' << a.table.metric << ',' << a.table.unit << ',' << csv_number(b.speed_rpm) << ','
          << csv_number(b.filling_rate) << ',' << csv_number(b.value) << ',' << o(b.baseline) << ','
          << o(b.reduction_db) << ',' << o(b.reduction_percent) << '\n';
    };
    rows(m, "measured");
    if (s) rows(*s, "simulated");
  }
  if (s && rep.comparison) {
    auto p = open(out_dir / "pairs.csv");
    write_pairs_csv(p, *rep.comparison, m, *s);
    auto sp = open(out_dir / "speeds.csv");
    write_speeds_csv(sp, *rep.comparison, m.table.unit);
  }
  const fs::path html = out_dir / "report.html";
  open(html) << rep.html;
  return html;
}

std::string render_report_html(const std::filesystem::path& session,
                               const std::optional<std::filesystem::path>& simulated,
                               const config::AnalysisConfig& cfg, const ReportOptions& options,
                               const ProgressFn& progress) {
  const SessionAnalysis m = analyze_session(session, cfg, progress);
  std::optional<SessionAnalysis> s;
  if (simulated) s = analyze_session(*simulated, cfg, progress);
  return build_report(m, s ? &*s : nullptr, options).html;
}

std::filesystem::path write_report(const std::filesystem::path& session,
                                   const std::optional<std::filesystem::path>& simulated,
                                   const std::filesystem::path& out_dir, const config::AnalysisConfig& cfg,
                                   const ReportOptions& options, const ProgressFn& progress) {
  const SessionAnalysis m = analyze_session(session, cfg, progress);
  std::optional<SessionAnalysis> s;
  if (simulated) s = analyze_session(*simulated, cfg, progress);
  std::optional<SessionAnalysis> u;
  if (options.uncalibrated_sim) u = analyze_session(*options.uncalibrated_sim, cfg, progress);
  const Report rep = build_report(m, s ? &*s : nullptr, options, u ? &*u : nullptr);
  return write_report_files(rep, out_dir, m, s ? &*s : nullptr);
}

}  // namespace pdrig::compare
