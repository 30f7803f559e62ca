// CSV export: one file per run, header "time_s,<axis>,...", one row per frame;
// samples with 9 significant digits (every float32 reads back exactly), time
// k / sample_rate_hz with 17. With spectra also <stem>.spectra.csv:
// "frequency_hz,psd_<axis>...,amplitude_<axis>..." with 17 significant digits.
// A comment line (#) first gives run label, sensor, unit and operating point; pdrig's
// own CSV importer skips it, and its time column gives the rate back.

#include <cstdio>
#include <memory>

#include "daq/export/session_export.hpp"

namespace pdrig::daq::exporters {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File create(const std::filesystem::path& p) {
  File f(std::fopen(p.c_str(), "w"));
  if (!f) throw FormatError(p.string() + ": cannot create");
  return f;
}

void finish(File f, const std::filesystem::path& p) {
  const bool bad = std::ferror(f.get()) != 0;
  if (std::fclose(f.release()) != 0 || bad) throw FormatError(p.string() + ": write failed (disk full?)");
}

}  // namespace

void write_csv(const SessionInfo& s, const std::vector<ExportRun>& runs,
               const std::filesystem::path& folder) {
  for (const ExportRun& r : runs) {
    const std::size_t n_axes = r.sensor->axes.size();
    const std::filesystem::path p = folder / (file_stem(s, r) + ".csv");
    File f = create(p);
    std::fprintf(f.get(), "# run=%s sensor=%s unit=%s speed_rpm=%.17g filling_rate=%.17g sample_rate_hz=%.17g\n",
                 r.run.label.c_str(), r.sensor->id.c_str(), r.sensor->unit.c_str(), r.run.speed_rpm,
                 r.run.filling_rate, r.sensor->sample_rate_hz);
    std::fprintf(f.get(), "time_s");
    for (const auto& a : r.sensor->axes) std::fprintf(f.get(), ",%s", a.c_str());
    std::fprintf(f.get(), "\n");
    for (std::size_t k = 0; k < r.frames; ++k) {
      std::fprintf(f.get(), "%.17g", static_cast<double>(k) / r.sensor->sample_rate_hz);
      for (std::size_t a = 0; a < n_axes; ++a)
        std::fprintf(f.get(), ",%.9g", static_cast<double>(r.samples[k * n_axes + a]));
      std::fprintf(f.get(), "\n");
    }
    finish(std::move(f), p);
    if (!r.has_spectra) continue;
    const std::filesystem::path q = folder / (file_stem(s, r) + ".spectra.csv");
    File g = create(q);
    std::fprintf(g.get(), "# run=%s sensor=%s psd_unit=%s amplitude_unit=%s\nfrequency_hz",
                 r.run.label.c_str(), r.sensor->id.c_str(), r.psd_unit.c_str(), r.sensor->unit.c_str());
    for (const auto& a : r.sensor->axes) std::fprintf(g.get(), ",psd_%s", a.c_str());
    for (const auto& a : r.sensor->axes) std::fprintf(g.get(), ",amplitude_%s", a.c_str());
    std::fprintf(g.get(), "\n");
    for (std::size_t b = 0; b < r.frequency_hz.size(); ++b) {
      std::fprintf(g.get(), "%.17g", r.frequency_hz[b]);
      for (std::size_t a = 0; a < n_axes; ++a) std::fprintf(g.get(), ",%.17g", r.psd[a][b]);
      for (std::size_t a = 0; a < n_axes; ++a) std::fprintf(g.get(), ",%.17g", r.amplitude[a][b]);
      std::fprintf(g.get(), "\n");
    }
    finish(std::move(g), q);
  }
}

}  // namespace pdrig::daq::exporters
