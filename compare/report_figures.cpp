#include "compare/report_figures.hpp"

#include <algorithm>
#include <cmath>

#include "compare/report_runs.hpp"
#include "compare/report_sections.hpp"
#include "compare/report_text.hpp"

namespace pdrig::compare::detail {

namespace {

// Measured blue (no particles: green), simulated red (no particles: ochre).
const char* color_measured = "#1f4e9c";
const char* color_measured_0 = "#1e8449";
const char* color_simulated = "#c0392b";
const char* color_simulated_0 = "#b9770e";

struct SpectrumFigure {
  svg::Plot plot;
  double peak = 0;
  std::string resolution;  ///< "name: df Hz, T s" per curve, for the caption
};

void add_spectrum(SpectrumFigure& f, const std::string& name, const daq::RunResult& r, const std::string& axis,
                  svg::Stroke stroke, const std::string& color, double max_hz) {
  const std::size_t a = axis_of(r, axis);
  if (a == npos) return;
  svg::Series s;
  s.name = name;
  // The caption states each curve's frequency resolution and record length: the two sides
  // of a comparison are often analysed from records of very different length.
  f.resolution += std::string(f.resolution.empty() ? "" : "; ") + name + ": " + plain(r.psd.bin_width_hz(), "%.3g") +
                  " Hz, " + plain(r.duration_s, "%.3g") + " s";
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
  out.section = section::spectra;
  out.caption = caption + (caption.empty() || caption.back() == ' ' ? "" : " ") +
                "Frequency resolution (Welch bin width) and record length: " + f.resolution + ".";
  out.plot = std::move(f.plot);
  out.svg = svg::render(out.plot);
  return out;
}

Figure finish(svg::Plot&& p, const char* section, const std::string& caption) {
  Figure out;
  out.name = p.id;
  out.section = section;
  out.caption = caption;
  out.plot = std::move(p);
  out.svg = svg::render(out.plot);
  return out;
}

/// The legend's word for the lowest filled point: "(best)" only where the rule names it.
std::string best_or_lowest(const daq::StudyBest& b) { return b.optimum ? " (best)" : " (lowest)"; }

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
  return finish(std::move(f), caption + ". ", range_db);
}

/// What one speed of the measured session has to draw: its no-particle run (m0) and
/// best run (mbest), and the simulated session's nearest speed column (srpm) with its
/// no-particle (s0) and best (sbest) runs; npos / NaN / nullptr where there is none.
struct SpeedRuns {
  double rpm;
  std::string tag;                     ///< speed_tag(rpm)
  const daq::StudyBest* mb = nullptr;  ///< measured best at rpm
  std::size_t m0 = npos, mbest = npos;
  double srpm = NAN;
  const daq::StudyBest* sb = nullptr;  ///< simulated best at srpm
  std::size_t s0 = npos, sbest = npos;
  std::string sim_at;                  ///< " at <srpm> rpm" when srpm is not rpm, else ""
};

SpeedRuns speed_runs(const SessionAnalysis& m, const SessionAnalysis* s, double rpm) {
  SpeedRuns p;
  p.rpm = rpm;
  p.tag = speed_tag(rpm);
  p.mb = best_at(m.table, rpm);
  p.m0 = find_run(m, rpm, 0.0);
  p.mbest = p.mb && std::isfinite(p.mb->filling_rate) ? find_run(m, rpm, p.mb->filling_rate) : npos;
  // Simulated side: the nearest simulated speed column.
  if (s) {
    const std::size_t c = nearest_column(s->table, rpm);
    if (c != npos) {
      p.srpm = s->table.speeds_rpm[c];
      p.sb = best_at(s->table, p.srpm);
      p.s0 = find_run(*s, p.srpm, 0.0);
      p.sbest = p.sb && std::isfinite(p.sb->filling_rate) ? find_run(*s, p.srpm, p.sb->filling_rate) : npos;
    }
  }
  p.sim_at = s && std::isfinite(p.srpm) && !near_speed(p.srpm, rpm) ? " at " + speed_text(p.srpm) : "";
  return p;
}

/// The spectrum figures' common settings.
struct SpectrumSettings {
  std::string axis;
  double max_hz;
  int harmonics;
  double range_db;
};

/// spectra-<rpm>rpm-particles: no-particle and best runs, measured and simulated.
Figure particles_figure(const SpeedRuns& p, const SessionAnalysis& m, const SessionAnalysis* s,
                        const SpectrumSettings& st) {
  const std::string& axis = st.axis;
  const double max_hz = st.max_hz;
  const daq::RunResult& ref = m.runs[p.m0 != npos ? p.m0 : p.mbest != npos ? p.mbest : 0];
  SpectrumFigure f = spectrum_figure("spectra-" + p.tag + "-particles",
                                     "Spectra with and without particles, " + speed_text(p.rpm) + ", axis " + axis,
                                     ref, max_hz, st.harmonics);
  if (p.m0 != npos) add_spectrum(f, "measured 0 %", m.runs[p.m0], axis, svg::Stroke::dashed, color_measured_0, max_hz);
  if (p.mbest != npos)
    add_spectrum(f, "measured " + fill_text(p.mb->filling_rate) + best_or_lowest(*p.mb), m.runs[p.mbest], axis,
                 svg::Stroke::dashed, color_measured, max_hz);
  if (p.s0 != npos)
    add_spectrum(f, "simulated 0 %" + p.sim_at, s->runs[p.s0], axis, svg::Stroke::solid, color_simulated_0, max_hz);
  if (p.sbest != npos)
    add_spectrum(f, "simulated " + fill_text(p.sb->filling_rate) + best_or_lowest(*p.sb) + p.sim_at, s->runs[p.sbest], axis,
                 svg::Stroke::solid, color_simulated, max_hz);
  return finish(std::move(f),
                "Amplitude spectra (peak amplitude per bin, Welch) of the run without particles and "
                "of the best filling rate at " + speed_text(p.rpm) +
                    " (where none is named, the lowest filled point: docs/report.md)" +
                    (s ? ": measured dashed, simulated solid." : ", measured (dashed).") +
                    " Dotted vertical lines: gear-mesh harmonics.",
                st.range_db);
}

/// spectra-<rpm>rpm-no-particles: measured and simulated at 0 % (needs p.m0).
Figure no_particles_figure(const SpeedRuns& p, const SessionAnalysis& m, const SessionAnalysis& s,
                           const SpectrumSettings& st) {
  SpectrumFigure f = spectrum_figure("spectra-" + p.tag + "-no-particles",
                                     "Measured and simulated spectra without particles, " + speed_text(p.rpm) +
                                         ", axis " + st.axis,
                                     m.runs[p.m0], st.max_hz, st.harmonics);
  add_spectrum(f, "measured 0 %", m.runs[p.m0], st.axis, svg::Stroke::dashed, color_measured, st.max_hz);
  if (p.s0 != npos)
    add_spectrum(f, "simulated 0 %" + p.sim_at, s.runs[p.s0], st.axis, svg::Stroke::solid, color_simulated, st.max_hz);
  return finish(std::move(f),
                "No-particle run at " + speed_text(p.rpm) + ": measured dashed, simulated solid" +
                    (p.s0 == npos ? " (no simulated run without particles)." : "."),
                st.range_db);
}

/// spectra-<rpm>rpm-best-fill: the measured best run and the simulated run paired with
/// it, an exact pair preferred (needs p.mbest).
Figure best_fill_figure(const SpeedRuns& p, const SessionAnalysis& m, const SessionAnalysis& s,
                        const Comparison& c, const SpectrumSettings& st) {
  std::size_t sp = npos;
  for (const auto& pair : c.pairs)
    if (pair.measured == p.mbest && (sp == npos || pair.match == Match::exact)) sp = pair.simulated;
  const std::string at = p.mb->optimum ? "the best filling rate" : "the lowest filled point (no optimum named)";
  SpectrumFigure f = spectrum_figure("spectra-" + p.tag + "-best-fill",
                                     "Measured and simulated spectra at " + at + ", " + speed_text(p.rpm) +
                                         ", axis " + st.axis,
                                     m.runs[p.mbest], st.max_hz, st.harmonics);
  add_spectrum(f, "measured " + fill_text(p.mb->filling_rate), m.runs[p.mbest], st.axis, svg::Stroke::dashed,
               color_measured, st.max_hz);
  if (sp != npos)
    add_spectrum(f,
                 "simulated " + fill_text(s.runs[sp].run.filling_rate) +
                     (near_speed(s.runs[sp].run.speed_rpm, p.rpm) ? "" : " at " + speed_text(s.runs[sp].run.speed_rpm)),
                 s.runs[sp], st.axis, svg::Stroke::solid, color_simulated, st.max_hz);
  return finish(std::move(f),
                "Measured " + (p.mb->optimum ? "best filling rate" : "lowest filled point (" + p.mb->verdict + ")") +
                    " at " + speed_text(p.rpm) + " (dashed)" +
                    (sp == npos ? "; no simulated run is paired with it, so it is drawn alone."
                                : " and the simulated run paired with it (solid)."),
                st.range_db);
}

/// One column of a study table (the runs at one speed) as a series against filling rate [%].
svg::Series column_series(const daq::StudyTable& t, std::size_t c, const std::string& name, svg::Stroke st,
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
  return se;
}

/// rms-<rpm>rpm: the table metric against filling rate, measured and simulated.
Figure rms_figure(const SpeedRuns& p, const SessionAnalysis& m, const SessionAnalysis* s) {
  svg::Plot plot;
  plot.id = "rms-" + p.tag;
  plot.title = m.table.metric + " against filling rate, " + speed_text(p.rpm);
  plot.x = {"filling rate", "%", svg::Scale::linear, 0, 100};
  plot.y = {m.table.metric, m.table.unit, svg::Scale::linear, 0};
  plot.series.push_back(column_series(m.table, nearest_column(m.table, p.rpm), "measured", svg::Stroke::dashed,
                                      color_measured, svg::Dot::circle));
  if (s && std::isfinite(p.srpm))
    plot.series.push_back(column_series(s->table, nearest_column(s->table, p.rpm), "simulated" + p.sim_at,
                                        svg::Stroke::solid, color_simulated, svg::Dot::square));
  std::string verdicts = p.mb ? " Best filling rate measured: " + p.mb->verdict : std::string();
  if (p.sb) verdicts += "; simulated" + p.sim_at + ": " + p.sb->verdict;
  return finish(std::move(plot), section::rms, "The table metric (" + m.table.metric + ") of every run at " + speed_text(p.rpm) +
                                     " against its filling rate" +
                                     (s ? ": measured dashed with circles, simulated solid with squares." : ".") +
                                     verdicts + (verdicts.empty() ? "" : "."));
}

}  // namespace

double max_frequency(const SessionAnalysis& m, const SessionAnalysis* s, const ReportOptions& o) {
  double nyq = INFINITY;
  for (const auto& r : m.runs) nyq = std::min(nyq, r.sample_rate_hz / 2);
  if (s)
    for (const auto& r : s->runs) nyq = std::min(nyq, r.sample_rate_hz / 2);
  return o.spectrum_max_hz > 0 ? std::min(o.spectrum_max_hz, nyq) : nyq;
}

std::vector<Figure> report_figures(const SessionAnalysis& m, const SessionAnalysis* s, const SessionAnalysis* u,
                                   const Comparison* c, const ReportOptions& o, double max_hz) {
  const SpectrumSettings st{o.axis, max_hz, o.compare.mesh_harmonics, o.spectrum_range_db};
  std::vector<Figure> figures;
  for (double rpm : m.table.speeds_rpm) {
    if (!std::isfinite(rpm)) continue;
    const SpeedRuns p = speed_runs(m, s, rpm);
    if (p.m0 != npos || p.mbest != npos) figures.push_back(particles_figure(p, m, s, st));
    if (s && p.m0 != npos) figures.push_back(no_particles_figure(p, m, *s, st));
    if (s && u && p.m0 != npos)
      figures.push_back(calibration_figure(m.runs[p.m0], *u, *s, rpm, st.axis, max_hz, st.harmonics, st.range_db));
    if (s && p.mbest != npos) figures.push_back(best_fill_figure(p, m, *s, *c, st));
    figures.push_back(rms_figure(p, m, s));
  }
  return figures;
}

}  // namespace pdrig::compare::detail
