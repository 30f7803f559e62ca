#include "daq/session_input.hpp"

#include <cmath>

#include "config/version.hpp"
#include "daq/formats/open_file.hpp"
#include "daq/recording_reader.hpp"

namespace pdrig::daq {

namespace fs = std::filesystem;

namespace {

std::string mapping_text(const SourceInfo& si) {
  std::string s;
  for (std::size_t i = 0; i < si.axes.size(); ++i) {
    if (!s.empty()) s += ',';
    s += si.axes[i];
    s += '=';
    s += i < si.channels.size() ? si.channels[i] : "?";
  }
  return s;
}

SensorInfo sensor_of(const SourceInfo& si, const std::string& id, const std::string& location) {
  SensorInfo s;
  s.id = id;
  s.location = location;
  s.sample_rate_hz = si.sample_rate_hz;
  s.axes = si.axes;
  s.unit = si.unit;
  s.sensitivity = si.sensitivity_text;
  s.axis_mapping = mapping_text(si);
  return s;
}

/// Sensor data of a new file must match the session's first file.
void check_same_sensor(const SensorInfo& a, const SourceInfo& b) {
  if (std::abs(a.sample_rate_hz - b.sample_rate_hz) > 1e-9 * a.sample_rate_hz)
    throw FormatError(b.origin + ": sample rate " + std::to_string(b.sample_rate_hz) +
                      " Hz differs from the session's " + std::to_string(a.sample_rate_hz) +
                      " Hz; put files of different rates in separate sessions");
  if (a.axes != b.axes || a.unit != b.unit)
    throw FormatError(b.origin + ": axes or unit (" + b.unit +
                      ") differ from the session's first file (" + a.unit + ")");
}

}  // namespace

std::unique_ptr<SampleSource> open_any_source(const fs::path& file, const ImportOptions& opts) {
  if (!fs::exists(file)) throw FormatError(file.string() + ": no such file");
  if (opts.format == "hdf5" || (opts.format == "auto" && is_hdf5_file(file))) {
    RecordingReader r(file);
    if (r.session().sensors.size() != 1)
      throw FormatError(file.string() + ": holds " + std::to_string(r.session().sensors.size()) +
                        " sensors; analyse it as a session");
    return r.open_sensor(0);
  }
  auto src = open_recorded_file(file, opts);
  if (!src) throw FormatError(file.string() + ": unrecognised file format");
  return src;
}

SessionInput open_session_input(const fs::path& file, const ImportOptions& opts,
                                const RunDefaults& defaults) {
  if (!fs::exists(file)) throw FormatError(file.string() + ": no such file");
  SessionInput in;
  in.origin = file;
  if (opts.format == "hdf5" || (opts.format == "auto" && is_hdf5_file(file))) {
    auto reader = std::make_shared<RecordingReader>(file);
    in.info = reader->session();
    std::vector<RunInfo> runs = std::move(in.info.runs);
    in.info.runs.clear();
    for (std::size_t i = 0; i < runs.size(); ++i)
      in.add_run(runs[i], [reader, i] { return reader->open_run(i); });
    return in;
  }
  if (file.extension() == ".json") return open_session_manifest(file);

  auto probe = open_any_source(file, opts);
  const SourceInfo& si = probe->info();
  in.info.session_id = file.stem().string();
  in.info.source = "measured";
  in.info.software_version = config::software_version;
  in.info.sensors.push_back(sensor_of(si, defaults.sensor_id, defaults.location));
  in.info.gaps.resize(1);
  RunInfo run;
  run.label = file.stem().string();
  run.sensor_id = defaults.sensor_id;
  run.speed_rpm = std::isnan(defaults.speed_rpm) && si.speed_rpm ? *si.speed_rpm : defaults.speed_rpm;
  run.filling_rate = defaults.filling_rate;
  run.particle_material = defaults.particle_material;
  run.particle_diameter_m = defaults.particle_diameter_m;
  run.sample_count = si.frame_count ? static_cast<std::int64_t>(*si.frame_count) : 0;
  in.add_run(run, [file, opts] { return open_any_source(file, opts); });
  return in;
}

SessionInput open_session_files(const std::vector<fs::path>& files, const ImportOptions& opts,
                                const RunDefaults& defaults) {
  if (files.empty()) throw FormatError("no input files");
  if (files.size() == 1) return open_session_input(files[0], opts, defaults);
  SessionInput in;
  in.origin = files[0];
  for (const auto& f : files) {
    if (is_hdf5_file(f) || f.extension() == ".json")
      throw FormatError(f.string() + ": HDF5 sessions and manifests cannot be merged with other "
                        "files; give them alone");
    SessionInput one = open_session_input(f, opts, defaults);
    if (in.info.sensors.empty()) {
      in.info = one.info;
      in.info.runs.clear();
      in.info.session_id = "session";
    } else {
      auto probe = one.open_run(0);
      check_same_sensor(in.info.sensors[0], probe->info());
    }
    in.add_run(one.info.runs[0], [f, opts] { return open_any_source(f, opts); });
  }
  return in;
}

ImportOptions import_options_of(const config::SensorConfig& s) {
  ImportOptions o;
  o.format = s.format;
  o.sample_rate_hz = s.sample_rate_hz;
  o.channels = s.channels;
  o.axes = s.axes;
  o.time_column = s.time_column;
  o.unit = s.unit;
  o.sensitivity = s.sensitivity;
  o.offset = s.offset;
  return o;
}

SessionInput open_session_manifest(const fs::path& manifest) {
  const config::SessionManifest m = config::SessionManifest::load_file(manifest);
  const ImportOptions opts = import_options_of(m.sensor);
  SessionInput in;
  in.origin = manifest;
  in.info.session_id = m.session_id;
  in.info.description = m.description;
  in.info.source = m.source;
  in.info.software_version = config::software_version;
  in.info.rig = {m.rig.name, m.rig.driver_teeth, m.rig.driven_teeth};
  in.info.gaps.resize(1);
  for (const auto& r : m.runs) {
    auto probe = open_any_source(r.file, opts);
    const SourceInfo& si = probe->info();
    if (in.info.sensors.empty())
      in.info.sensors.push_back(sensor_of(si, m.sensor.id, m.sensor.location));
    else
      check_same_sensor(in.info.sensors[0], si);
    RunInfo run;
    run.label = r.label;
    run.sensor_id = m.sensor.id;
    run.speed_rpm = std::isnan(r.speed_rpm) && si.speed_rpm ? *si.speed_rpm : r.speed_rpm;
    run.filling_rate = r.filling_rate;
    run.particle_material = r.particle_material;
    run.particle_diameter_m = r.particle_diameter_m;
    run.sample_count = si.frame_count ? static_cast<std::int64_t>(*si.frame_count) : 0;
    fs::path file = r.file;
    in.add_run(run, [file, opts] { return open_any_source(file, opts); });
  }
  return in;
}

}  // namespace pdrig::daq
