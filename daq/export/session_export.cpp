#include "daq/export/session_export.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <set>

#include "config/params.hpp"
#include "daq/run_analysis.hpp"

namespace pdrig::daq {

namespace fs = std::filesystem;

namespace {

std::vector<std::size_t> chosen_runs(const SessionInput& in, const std::vector<std::string>& labels) {
  std::vector<std::size_t> out;
  std::set<std::string> known;
  for (const RunInfo& r : in.info.runs) known.insert(r.label);
  for (const std::string& l : labels)
    if (!known.count(l)) {
      std::string list;
      for (const auto& k : known) {
        if (!list.empty()) list += ", ";
        list += k;
      }
      throw config::ConfigError("--runs " + l + ": no run of that label in " + in.origin.string() +
                                " (runs: " + list + ")");
    }
  for (std::size_t i = 0; i < in.info.runs.size(); ++i)
    if (labels.empty() || std::find(labels.begin(), labels.end(), in.info.runs[i].label) != labels.end())
      out.push_back(i);
  return out;
}

ExportRun load_run(const SessionInput& in, std::size_t i, const ExportOptions& opts) {
  ExportRun r;
  r.index = i;
  r.run = in.info.runs[i];
  for (std::size_t s = 0; s < in.info.sensors.size(); ++s)
    if (in.info.sensors[s].id == r.run.sensor_id) {
      r.sensor = &in.info.sensors[s];
      r.sensor_index = s;
    }
  if (!r.sensor)
    throw FormatError(in.origin.string() + ": run " + r.run.label + " names unknown sensor " +
                      r.run.sensor_id);
  auto src = in.open_run(i);
  const std::size_t n_axes = src->info().axes.size();
  std::vector<float> block(8192 * n_axes);
  std::size_t n;
  while ((n = src->read(block)) > 0)
    r.samples.insert(r.samples.end(), block.begin(), block.begin() + static_cast<std::ptrdiff_t>(n * n_axes));
  r.frames = r.samples.size() / n_axes;
  if (opts.spectra) {
    const RunResult res = analyze_run(in, i, opts.analysis);
    r.has_spectra = true;
    r.frequency_hz = res.psd.frequency_hz;
    r.psd = res.psd.value;
    r.psd_unit = res.psd.unit;
    r.amplitude = res.amplitude.amplitude;
  }
  return r;
}

fs::path hidden_sibling(const fs::path& out) {
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(dir))
    throw config::ConfigError("--out " + out.string() + ": folder " + dir.string() + " does not exist");
  std::string name = ".";  // hidden sibling: same file system, so rename() is atomic
  name += out.filename().string();
  name += ".partial-";
  name += std::to_string(::getpid());
  return dir / name;
}

}  // namespace

ExportSummary export_session(const SessionInput& input, const fs::path& out,
                             const ExportOptions& opts,
                             const std::function<void(std::size_t, std::size_t)>& progress) {
  static const std::set<std::string> formats{"uff58", "mat", "wav", "csv"};
  if (!formats.count(opts.format))
    throw config::ConfigError("--format " + opts.format + ": expected uff58, mat, wav or csv");
  if (opts.binary && opts.format != "uff58")
    throw config::ConfigError("--binary: only for --format uff58 (dataset 58b)");
  if (opts.spectra && opts.format == "wav")
    throw config::ConfigError("--spectra: a WAV file holds time histories only; use uff58, mat or csv");
  if (opts.mat_version != "v5" && opts.mat_version != "v7.3")
    throw config::ConfigError("--mat-version " + opts.mat_version + ": expected v5 or v7.3");
  const std::vector<std::size_t> chosen = chosen_runs(input, opts.runs);
  if (chosen.empty()) throw config::ConfigError(input.origin.string() + ": holds no runs to export");

  std::vector<ExportRun> runs;
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    if (progress) progress(k, chosen.size());
    runs.push_back(load_run(input, chosen[k], opts));
    if (opts.format == "wav") {
      const double fs_hz = runs.back().sensor->sample_rate_hz;
      if (fs_hz != static_cast<double>(static_cast<int>(fs_hz)))
        throw config::ConfigError("--format wav: sensor " + runs.back().sensor->id + " samples at " +
                                  std::to_string(fs_hz) + " Hz; a WAV header holds whole Hz only");
    }
  }
  const fs::path temp = hidden_sibling(out);
  std::error_code ec;
  fs::remove_all(temp, ec);
  try {
    if (opts.format == "uff58") exporters::write_uff58(input.info, runs, temp, opts.binary);
    if (opts.format == "mat") exporters::write_mat(input.info, runs, temp, opts.mat_version);
    if (opts.format == "wav" || opts.format == "csv") {
      fs::create_directory(temp);
      if (opts.format == "wav") exporters::write_wav(input.info, runs, temp);
      else exporters::write_csv(input.info, runs, temp);
    }
    if (fs::is_directory(out) && (opts.format == "wav" || opts.format == "csv")) {
      // Replace the files we write, keep anything else in an existing folder.
      for (const auto& e : fs::directory_iterator(temp)) fs::rename(e.path(), out / e.path().filename());
      fs::remove(temp);
    } else {
      fs::rename(temp, out);
    }
  } catch (...) {
    fs::remove_all(temp, ec);
    throw;
  }
  ExportSummary sum;
  sum.runs = runs.size();
  for (const ExportRun& r : runs) {
    const std::size_t axes = r.sensor->axes.size();
    if (opts.format == "uff58") sum.datasets += axes * (r.has_spectra ? 3 : 1);
    else if (opts.format == "mat") sum.datasets += 1;
    else sum.datasets += 1 + (r.has_spectra ? 1 : 0);
  }
  return sum;
}

namespace exporters {

std::string file_stem(const SessionInfo& s, const ExportRun& r) {
  std::string stem;
  for (char c : r.run.label) {
    if (c == '%') stem += "pct";
    else if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') stem += c;
    else stem += '_';
  }
  if (stem.empty()) stem = "run_" + std::to_string(r.index);
  if (s.sensors.size() > 1) stem += "." + r.sensor->id;
  const auto same = std::count_if(s.runs.begin(), s.runs.end(), [&](const RunInfo& o) {
    return o.label == r.run.label && o.sensor_id == r.run.sensor_id;
  });
  if (same > 1) stem += ".run" + std::to_string(r.index);
  return stem;
}

}  // namespace exporters

}  // namespace pdrig::daq
