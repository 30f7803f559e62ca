// WAV export through libsndfile: one file per run, IEEE float32 (the recorded
// samples exactly), one channel per axis in the sensor's axis order, the header's
// rate = the sensor's rate (whole Hz only). The run's metadata goes into the
// file's comment string (libsndfile SF_STR_COMMENT, a LIST/INFO ICMT chunk):
// "label=... sensor=... axes=x,y,z unit=m/s^2 speed_rpm=... filling_rate=...".

#include <sndfile.h>

#include <cmath>
#include <cstdio>

#include "daq/export/session_export.hpp"

namespace pdrig::daq::exporters {

namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

void write_wav(const SessionInfo& s, const std::vector<ExportRun>& runs,
               const std::filesystem::path& folder) {
  for (const ExportRun& r : runs) {
    const std::filesystem::path file = folder / (file_stem(s, r) + ".wav");
    SF_INFO info{};
    info.samplerate = static_cast<int>(r.sensor->sample_rate_hz);
    info.channels = static_cast<int>(r.sensor->axes.size());
    info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
    SNDFILE* f = sf_open(file.c_str(), SFM_WRITE, &info);
    if (!f) throw FormatError(file.string() + ": cannot create WAV: " + sf_strerror(nullptr));
    std::string axes;
    for (const auto& a : r.sensor->axes) {
      if (!axes.empty()) axes += ',';
      axes += a;
    }
    const std::string comment = "label=" + r.run.label + " sensor=" + r.sensor->id + " axes=" + axes +
                                " unit=" + r.sensor->unit + " speed_rpm=" + num(r.run.speed_rpm) +
                                " filling_rate=" + num(r.run.filling_rate);
    sf_set_string(f, SF_STR_COMMENT, comment.c_str());
    sf_set_string(f, SF_STR_SOFTWARE, s.software_version.c_str());
    const sf_count_t n = sf_writef_float(f, r.samples.data(), static_cast<sf_count_t>(r.frames));
    const int rc = sf_close(f);
    if (n != static_cast<sf_count_t>(r.frames) || rc != 0)
      throw FormatError(file.string() + ": WAV write failed after " + std::to_string(n) + " frames");
  }
}

}  // namespace pdrig::daq::exporters
