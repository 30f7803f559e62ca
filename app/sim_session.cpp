#include "app/sim_session.hpp"

#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <unistd.h>

#include "app/cli.hpp"
#include "config/params.hpp"
#include "config/version.hpp"
#include "daq/hdf5_handle.hpp"
#include "daq/recording_reader.hpp"
#include "daq/recording_writer.hpp"

namespace pdrig::app {

namespace h5 = daq::h5;

namespace {

std::string model_text(const sim::SimCase& c) {
  std::string m = "lumped gear pair (Kahraman-Singh, sim/gear)";
  const bool elastic_walls =
      c.flexible_body && c.flexible_body->value("elastic_walls", std::string("rigid_part")) == "rigid_part";
  if (c.damper)
    m += std::string(" + DEM damper in the driver's cavity, co-rotating frame, ") +
         (elastic_walls ? "cavity walls following the rigid part of the FE body's elastic motion" : "rigid cavity walls") +
         " (sim/coupling)";
  if (c.flexible_body) {
    if (c.flexible_body->value("coupling", std::string("two_way")) == "two_way")
      m += " + finite-element driver body clamped at the bore, two-way (its modes in the gear model's equations; "
           "docs/flexible-body.md)";
    else
      m += " + finite-element driver body clamped at the bore, one-way (driven by the hub motion, mesh force and "
           "particle wall loads; not fed back into the gear model; docs/flexible-body.md)";
  }
  return m;
}

std::string run_group_name(std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "run_%04zu", i);
  return name;
}

void write_dataset(hid_t group, const char* name, const std::vector<double>& v, hsize_t columns, const std::string& file) {
  hsize_t dims[2] = {v.size() / columns, columns};
  h5::Handle space(H5Screate_simple(columns == 1 ? 1 : 2, dims, nullptr), H5Sclose);
  h5::Handle ds(h5::check(H5Dcreate2(group, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), file, name),
                H5Dclose);
  h5::check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), file, name);
}

std::vector<double> read_dataset(hid_t group, const char* name, const std::string& file) {
  if (!h5::exists(group, name)) return {};
  h5::Handle ds(h5::check(H5Dopen2(group, name, H5P_DEFAULT), file, name), H5Dclose);
  h5::Handle space(H5Dget_space(ds), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<double> v(static_cast<std::size_t>(n));
  if (n > 0) h5::check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), file, name);
  return v;
}

void write_simulation_group(const std::string& file, const sim::SimCase& c, const std::vector<sim::PointResult>& points) {
  h5::Handle f(h5::check(H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), file, "reopen"), H5Fclose);
  h5::Handle g = h5::create_group(f, "simulation", file);
  h5::write_attr(g, "case_file", c.file);
  h5::write_attr(g, "case_digest", case_digest(c.text));
  h5::write_attr(g, "case_text", c.text);
  h5::write_attr(g, "model", model_text(c));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const sim::PointResult& r = points[i];
    h5::Handle rg = h5::create_group(g, run_group_name(i), file);
    h5::write_attr(rg, "speed_rpm", r.speed_rpm);
    h5::write_attr(rg, "filling_rate", r.filling_rate);
    h5::write_attr(rg, "particles", static_cast<std::int64_t>(r.particles));
    h5::write_attr(rg, "n_full", static_cast<std::int64_t>(r.n_full));
    h5::write_attr(rg, "dem_dt_s", r.dem_dt_s);
    h5::write_attr(rg, "rayleigh_time_s", r.rayleigh_time_s);
    h5::write_attr(rg, "stiffness_scale", r.stiffness_scale);
    h5::write_attr(rg, "coupling_interval_s", r.coupling_interval_s);
    h5::write_attr(rg, "load_scale", r.load_scale);
    if (r.anti_alias_oversampling > 1) {  // absent: point samples (the format before the option)
      h5::write_attr(rg, "anti_alias_oversampling", static_cast<std::int64_t>(r.anti_alias_oversampling));
      h5::write_attr(rg, "energy_window_s", r.energy_window_s);
    }
    h5::write_attr(rg, "dissipated_j", r.dissipated_j);
    h5::write_attr(rg, "dissipated_power_w", r.dissipated_power_w());
    h5::write_attr(rg, "work_on_gear_j", r.work_on_gear_j);
    h5::write_attr(rg, "stored_change_j", r.stored_change_j);
    h5::write_attr(rg, "wall_time_gear_s", r.wall_time_gear_s);
    h5::write_attr(rg, "wall_time_dem_s", r.wall_time_dem_s);
    h5::write_attr(rg, "wall_time_total_s", r.wall_time_total_s);
    if (r.flexible) {
      h5::write_attr(rg, "wall_time_flexible_s", r.wall_time_flexible_s);
      h5::write_attr(rg, "cavity_displacement_peak_m", r.cavity_displacement_peak_m);
      h5::write_attr(rg, "cavity_followed_peak_m", r.cavity_followed_peak_m);
      h5::write_attr(rg, "cavity_unfollowed_peak_m", r.cavity_unfollowed_peak_m);
      h5::write_attr(rg, "modal_dissipated_j", r.modal_dissipated_j);
      h5::write_attr(rg, "body_mass_kg", r.body_mass_kg);
      h5::write_attr(rg, "body_inertia_kg_m2", r.body_inertia_kg_m2);
    }
    h5::write_attr(rg, "bearing_cap_run", static_cast<std::int64_t>(i));
    h5::write_attr(rg, "gear_centre_run", static_cast<std::int64_t>(points.size() + i));
    if (!r.bearing_force_n.empty()) {
      write_dataset(rg, "bearing_force_n", r.bearing_force_n, 6, file);
      h5::Handle bs(H5Dopen2(rg, "bearing_force_n", H5P_DEFAULT), H5Dclose);
      h5::write_attr(bs, "unit", std::string("N"));
      h5::write_attr(bs, "axis", std::string("driver.x,driver.y,driver.z,driven.x,driven.y,driven.z"));
      h5::write_attr(bs, "frame", std::string("model axes: x across, y along the line of action, z axial; force of "
                                              "each bearing on its housing"));
      h5::write_attr(bs, "sample_rate_hz", r.sample_rate_hz);
    }
    if (r.damper_force_n.empty()) continue;
    write_dataset(rg, "damper_force_n", r.damper_force_n, 2, file);
    write_dataset(rg, "damper_torque_n_m", r.damper_torque_n_m, 1, file);
    h5::Handle fs(H5Dopen2(rg, "damper_force_n", H5P_DEFAULT), H5Dclose);
    h5::write_attr(fs, "unit", std::string("N"));
    h5::write_attr(fs, "axis", std::string("x,y"));
    h5::write_attr(fs, "sample_rate_hz", r.sample_rate_hz);
    h5::Handle ts(H5Dopen2(rg, "damper_torque_n_m", H5P_DEFAULT), H5Dclose);
    h5::write_attr(ts, "unit", std::string("N m"));
    h5::write_attr(ts, "sample_rate_hz", r.sample_rate_hz);
  }
}

void fsync_file(const std::filesystem::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    (void)::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

void add_case_options(po::options_description& opts) {
  opts.add_options()
    ("config", po::value<std::string>(), "simulation case (JSON, docs/sim-case.md)")
    ("set", po::value<std::vector<std::string>>()->composing(),
     "override a case value, KEY.PATH=JSON (repeatable), e.g. --set damper.stiffness_scale=0.01")
    ("speed-rpm", po::value<std::string>(), "driver speeds [rpm]; default: the case's runs.speeds_rpm")
    ("fill", po::value<std::string>(), "filling rates (fraction or %); default: the case's runs.filling_rates");
}

CasePoints case_points_from(const po::variables_map& vm) {
  if (!vm.count("config")) throw config::ConfigError("--config CASE.json is required");
  CasePoints p{sim::load_sim_case(vm["config"].as<std::string>(),
                                  vm.count("set") ? vm["set"].as<std::vector<std::string>>() : std::vector<std::string>{}),
               {}, {}};
  p.speeds_rpm = p.c.speeds_rpm;
  p.filling_rates = p.c.filling_rates;
  if (vm.count("speed-rpm")) p.speeds_rpm = number_list(vm["speed-rpm"].as<std::string>(), "--speed-rpm");
  if (vm.count("fill")) {
    p.filling_rates.clear();
    for (const auto& f : split_list(vm["fill"].as<std::string>(), "--fill")) p.filling_rates.push_back(parse_fill(f, "--fill"));
  }
  sim::check_points(p.c, p.speeds_rpm, p.filling_rates, "--speed-rpm/--fill");
  return p;
}

/// One line per finished point: what was simulated and where the time went.
void print_point_summary(const sim::PointResult& r) {
  if (r.filling_rate == 0) {
    std::printf("  %s: no particles, %.3g s recorded, %.1f s wall\n", point_label(r.speed_rpm, 0).c_str(),
                r.duration_s(), r.wall_time_total_s);
  } else {
    std::printf("  %s: %lld particles (N_full %lld, load x %.3g), DEM dt %.3g s (T_R %.3g s, stiffness x %g), "
                "coupling %.3g s; %.3g s recorded, damper dissipates %.4g W; wall %.1f s (gear %.1f s, DEM %.1f s)\n",
                point_label(r.speed_rpm, r.filling_rate).c_str(), r.particles, r.n_full, r.load_scale, r.dem_dt_s,
                r.rayleigh_time_s, r.stiffness_scale, r.coupling_interval_s, r.duration_s(), r.dissipated_power_w(),
                r.wall_time_total_s, r.wall_time_gear_s, r.wall_time_dem_s);
  }
  if (r.flexible)
    std::printf("    flexible body: %.1f s wall, peak elastic cavity-wall displacement %.3g um (DEM walls follow "
                "%.3g um, not %.3g um), modal damping %.3g J\n",
                r.wall_time_flexible_s, r.cavity_displacement_peak_m * 1e6, r.cavity_followed_peak_m * 1e6,
                r.cavity_unfollowed_peak_m * 1e6, r.modal_dissipated_j);
  auto differs = [](double a, double b) { return std::abs(a - b) > 0.05 * std::max(std::abs(a), std::abs(b)); };
  if (r.flexible && r.driver_mass_kg > 0 &&
      (differs(r.body_mass_kg, r.driver_mass_kg) || differs(r.body_inertia_kg_m2, r.driver_inertia_kg_m2)))
    std::printf("    warning: the lumped driver (gear_pair.driver: %.4g kg, %.4g kg m^2) differs by more than 5 %% from "
                "the FE body (%.4g kg, %.4g kg m^2); they describe the same gear\n",
                r.driver_mass_kg, r.driver_inertia_kg_m2, r.body_mass_kg, r.body_inertia_kg_m2);
}

std::string case_digest(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

std::string point_label(double rpm, double phi) {
  char label[64];
  std::snprintf(label, sizeof label, "%.0frpm-%g%%", rpm, std::round(phi * 1e4) / 100);
  return label;
}

void write_sim_session(const std::filesystem::path& target, const sim::SimCase& c,
                       const std::vector<sim::PointResult>& points, const std::string& producer) {
  if (points.empty()) throw std::invalid_argument("simulated session " + target.string() + ": no points");
  const double rate = points.front().sample_rate_hz;
  daq::SessionInfo s;
  s.session_id = c.name;
  s.description = "SIMULATED by " + producer + " (" + c.file + "): " + c.description;
  s.source = "simulated";
  s.software_version = config::software_version;
  s.start_utc_ns = daq::utc_now_ns();
  s.rig = {c.name, c.driver_teeth, c.driven_teeth};
  // Two sensors (docs/sim-case.md, "Sensors"): the bearing-cap accelerometer through the
  // housing (what the bench measures; pdrig compare pairs it by default) and the gear
  // centre (the paper's simulated quantity). Runs: every point's bearing-cap run first,
  // then every point's gear-centre run, in point order.
  daq::SensorInfo cap;
  cap.id = "sim-bearing-cap";
  cap.location = c.bearing_cap_location;
  cap.sample_rate_hz = rate;
  cap.axes = {"x", "y", "z"};
  cap.unit = "m/s^2";
  const auto& ax = c.housing.at("sensor").at("axes");
  cap.axis_mapping = "sensor axes as mounted, in model axes (x across, y along the line of action, z axial): x=" +
                     ax.at("x").dump() + ",y=" + ax.at("y").dump() + ",z=" + ax.at("z").dump();
  cap.t0_utc_ns = s.start_utc_ns;
  daq::SensorInfo centre = cap;
  centre.id = "sim-gear-centre";
  centre.location = c.output.location;
  centre.axis_mapping = "x=across line of action,y=along line of action,z=axial";

  // The recording writer is atomic by itself; the /simulation group is added before
  // the final rename so that the target never exists without it.
  const std::filesystem::path partial = target.parent_path() / ("." + target.filename().string() + ".sim-partial");
  std::error_code ec;
  std::filesystem::remove(partial, ec);
  try {
    {
      daq::RecordingWriter w(partial, s);
      const std::size_t sc = w.add_sensor(cap), sg = w.add_sensor(centre);
      for (const auto& p : points)
        if (p.sample_rate_hz != rate)
          throw std::invalid_argument("simulated session " + target.string() + ": points at different sample rates");
      auto add_runs = [&](std::size_t si, const daq::SensorInfo& sensor, bool bearing_cap) {
        for (const auto& p : points) {
          daq::RunInfo run;
          run.label = point_label(p.speed_rpm, p.filling_rate);
          run.sensor_id = sensor.id;
          run.speed_rpm = p.speed_rpm;
          run.filling_rate = p.filling_rate;
          run.first_sample = w.frames(si);
          w.append(si, bearing_cap ? p.bearing_cap_xyz : p.acceleration_xyz);
          run.sample_count = w.frames(si) - run.first_sample;
          run.start_utc_ns = s.start_utc_ns + static_cast<std::int64_t>(run.first_sample / rate * 1e9);
          w.add_run(run);
        }
      };
      add_runs(sc, cap, true);
      add_runs(sg, centre, false);
      w.commit();
    }
    write_simulation_group(partial.string(), c, points);
    fsync_file(partial);
    std::filesystem::rename(partial, target);
  } catch (...) {
    std::filesystem::remove(partial, ec);
    throw;
  }
}

std::vector<sim::PointResult> read_sim_session(const std::filesystem::path& file, std::string* digest) {
  const std::string name = file.string();
  daq::RecordingReader reader(file);
  const auto& s = reader.session();
  if (s.source != "simulated") throw config::ConfigError(name + ": not a simulated session (source = " + s.source + ")");
  h5::Handle f(h5::check(H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), name, "open"), H5Fclose);
  if (!h5::exists(f, "simulation")) throw config::ConfigError(name + ": no /simulation group (not written by pdrig sim or sweep)");
  h5::Handle g = h5::open_group(f, "simulation", name);
  if (digest) *digest = h5::has_attr(g, "case_digest") ? h5::read_attr_string(g, "case_digest", name) : std::string();
  std::vector<sim::PointResult> out;
  // One /simulation/run_NNNN per point (files before the bearing-cap sensor: one run each).
  std::size_t points = 0;
  while (h5::exists(g, run_group_name(points))) ++points;
  for (std::size_t i = 0; i < points; ++i) {
    const std::string gname = run_group_name(i);
    if (!h5::exists(g, gname)) throw config::ConfigError(name + ": /simulation/" + gname + " missing");
    h5::Handle rg = h5::open_group(g, gname, name);
    const std::string where = name + ": /simulation/" + gname;
    sim::PointResult r;
    r.speed_rpm = h5::read_attr_double(rg, "speed_rpm", where);
    r.filling_rate = h5::read_attr_double(rg, "filling_rate", where);
    r.particles = h5::read_attr_int(rg, "particles", where);
    r.n_full = h5::read_attr_int(rg, "n_full", where);
    r.dem_dt_s = h5::read_attr_double(rg, "dem_dt_s", where);
    r.rayleigh_time_s = h5::read_attr_double(rg, "rayleigh_time_s", where);
    r.stiffness_scale = h5::read_attr_double(rg, "stiffness_scale", where);
    r.coupling_interval_s = h5::read_attr_double(rg, "coupling_interval_s", where);
    r.load_scale = h5::read_attr_double(rg, "load_scale", where);
    if (h5::has_attr(rg, "anti_alias_oversampling")) {
      r.anti_alias_oversampling = static_cast<int>(h5::read_attr_int(rg, "anti_alias_oversampling", where));
      r.energy_window_s = h5::read_attr_double(rg, "energy_window_s", where);
    }
    r.dissipated_j = h5::read_attr_double(rg, "dissipated_j", where);
    r.work_on_gear_j = h5::read_attr_double(rg, "work_on_gear_j", where);
    r.stored_change_j = h5::read_attr_double(rg, "stored_change_j", where);
    r.wall_time_gear_s = h5::read_attr_double(rg, "wall_time_gear_s", where);
    r.wall_time_dem_s = h5::read_attr_double(rg, "wall_time_dem_s", where);
    r.wall_time_total_s = h5::read_attr_double(rg, "wall_time_total_s", where);
    r.flexible = h5::has_attr(rg, "wall_time_flexible_s");
    if (r.flexible) {
      r.wall_time_flexible_s = h5::read_attr_double(rg, "wall_time_flexible_s", where);
      r.cavity_displacement_peak_m = h5::read_attr_double(rg, "cavity_displacement_peak_m", where);
      // Files from before the elastic walls have neither: the walls followed nothing.
      r.cavity_followed_peak_m = h5::has_attr(rg, "cavity_followed_peak_m")
                                     ? h5::read_attr_double(rg, "cavity_followed_peak_m", where) : 0.0;
      r.cavity_unfollowed_peak_m = h5::has_attr(rg, "cavity_unfollowed_peak_m")
                                       ? h5::read_attr_double(rg, "cavity_unfollowed_peak_m", where)
                                       : r.cavity_displacement_peak_m;
      r.modal_dissipated_j = h5::read_attr_double(rg, "modal_dissipated_j", where);
    }
    r.damper_force_n = read_dataset(rg, "damper_force_n", name);
    r.damper_torque_n_m = read_dataset(rg, "damper_torque_n_m", name);
    r.bearing_force_n = read_dataset(rg, "bearing_force_n", name);
    auto read_run = [&](std::size_t ri, std::vector<float>& samples) {
      if (ri >= s.runs.size()) throw config::ConfigError(where + ": names run " + std::to_string(ri) + ", which is missing");
      const auto& run = s.runs[ri];
      r.sample_rate_hz = s.sensors.at(reader.sensor_index(run.sensor_id)).sample_rate_hz;
      samples.resize(static_cast<std::size_t>(run.sample_count) * 3);
      auto src = reader.open_run(ri);
      std::size_t got = 0;
      while (got < static_cast<std::size_t>(run.sample_count)) {
        const std::size_t n = src->read(std::span<float>(samples).subspan(got * 3));
        if (n == 0) break;
        got += n;
      }
      if (got != static_cast<std::size_t>(run.sample_count)) throw config::ConfigError(where + ": run samples truncated");
    };
    const bool two = h5::has_attr(rg, "gear_centre_run");
    read_run(two ? static_cast<std::size_t>(h5::read_attr_int(rg, "gear_centre_run", where)) : i, r.acceleration_xyz);
    if (two) read_run(static_cast<std::size_t>(h5::read_attr_int(rg, "bearing_cap_run", where)), r.bearing_cap_xyz);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace pdrig::app
