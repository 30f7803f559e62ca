// UFF58 export: one dataset per run and axis (time response), and per run and axis
// the Welch PSD (function type 9) and amplitude spectrum (12) when spectra are asked
// for. The ID lines carry what pdrig's reader needs to rebuild the session exactly
// (docs/export.md): record 1 the run label, record 2 speed and filling rate, record 3
// the run's start (DD-MMM-YY HH:MM:SS UTC), record 4 session, run, sensor and axis,
// record 5 the exact sample rate and unit.

#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>

#include "config/params.hpp"
#include "daq/export/session_export.hpp"
#include "daq/formats/uff58.hpp"

namespace pdrig::daq::exporters {

namespace {

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string clip(std::string s, std::size_t n) { return s.size() > n ? s.substr(0, n) : s; }

std::string uff_date(std::int64_t utc_ns) {
  static const char* const months[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                       "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
  const std::time_t t = static_cast<std::time_t>(utc_ns / 1000000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::snprintf(b, sizeof b, "%02d-%s-%02d %02d:%02d:%02d", tm.tm_mday, months[tm.tm_mon],
                tm.tm_year % 100, tm.tm_hour, tm.tm_min, tm.tm_sec);
  return b;
}

int direction_of(const std::string& axis) {
  if (axis == "x") return 1;
  if (axis == "y") return 2;
  if (axis == "z") return 3;
  return 0;
}

/// Records 9: what the samples are. Acceleration in SI has the table's acceleration
/// code 12 with length exponent 1; any other unit is "general" (1) with its label.
Uff58Axis ordinate_of(const std::string& unit, const std::string& label, int power) {
  Uff58Axis a;
  const bool si = unit.find("m/s^2") != std::string::npos;
  a.data_type = si || unit == "g" ? 12 : 1;
  a.length_exponent = si ? power : 0;
  a.label = label;
  a.unit = clip(unit, 20);
  return a;
}

Uff58Dataset base(const SessionInfo& s, const ExportRun& r, std::size_t axis, const char* what) {
  const std::string& ax = r.sensor->axes[axis];
  Uff58Dataset d;
  d.id_lines[0] = clip(r.run.label, 80);
  d.id_lines[1] = clip("speed_rpm=" + num(r.run.speed_rpm) + " filling_rate=" + num(r.run.filling_rate), 80);
  d.id_lines[2] = uff_date(r.run.start_utc_ns);
  d.id_lines[3] = clip("session=" + s.session_id + " run=" + std::to_string(r.index) + " sensor=" +
                           r.sensor->id + " axis=" + ax,
                       80);
  d.id_lines[4] = clip(std::string("function=") + what + " sample_rate_hz=" +
                           num(r.sensor->sample_rate_hz) + " unit=" + r.sensor->unit,
                       80);
  d.function_id = 0;
  d.load_case = static_cast<int>(r.index) + 1;
  d.response_entity = clip(r.sensor->id, 10);
  d.response_node = static_cast<int>(r.sensor_index) + 1;
  d.response_direction = direction_of(ax);
  return d;
}

}  // namespace

void write_uff58(const SessionInfo& s, const std::vector<ExportRun>& runs,
                 const std::filesystem::path& path, bool binary) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw FormatError(path.string() + ": cannot create");
  int id = 0;
  for (const ExportRun& r : runs) {
    const std::size_t n_axes = r.sensor->axes.size();
    for (std::size_t a = 0; a < n_axes; ++a) {
      Uff58Dataset d = base(s, r, a, "time_history");
      d.function_type = 1;
      d.function_id = ++id;
      d.ordinate_type = binary ? 2 : 4;
      d.abscissa_min = 0;
      d.abscissa_increment = 1.0 / r.sensor->sample_rate_hz;
      d.abscissa = {17, 0, 0, 0, "Time", "s"};
      d.ordinate = ordinate_of(r.sensor->unit, "Acceleration", 1);
      d.values.resize(r.frames);
      for (std::size_t k = 0; k < r.frames; ++k) d.values[k] = r.samples[k * n_axes + a];
      daq::write_uff58(out, d, binary);
    }
    if (!r.has_spectra) continue;
    const double df = r.frequency_hz.size() > 1 ? r.frequency_hz[1] - r.frequency_hz[0] : 0;
    for (std::size_t a = 0; a < n_axes; ++a)
      for (int kind = 0; kind < 2; ++kind) {
        Uff58Dataset d = base(s, r, a, kind == 0 ? "psd" : "amplitude_spectrum");
        d.function_type = kind == 0 ? 9 : 12;
        d.function_id = ++id;
        d.ordinate_type = 4;
        d.abscissa_min = r.frequency_hz.empty() ? 0 : r.frequency_hz[0];
        d.abscissa_increment = df;
        d.abscissa = {18, 0, 0, 0, "Frequency", "Hz"};
        d.ordinate = kind == 0 ? ordinate_of(r.psd_unit, "PSD", 2)
                               : ordinate_of(r.sensor->unit, "Amplitude", 1);
        d.values = kind == 0 ? r.psd[a] : r.amplitude[a];
        daq::write_uff58(out, d, binary);
      }
  }
  out.flush();
  if (!out) throw FormatError(path.string() + ": write failed (disk full?)");
}

}  // namespace pdrig::daq::exporters
