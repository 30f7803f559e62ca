#include "app/sim_session.hpp"

#include <cmath>
#include <string_view>
#include <type_traits>
#include <variant>
#include <cstdio>
#include <fcntl.h>
#include <unistd.h>

#include "app/cli.hpp"
#include "app/energy_balance_warning.hpp"
#include "config/params.hpp"
#include "config/version.hpp"
#include "daq/hdf5_handle.hpp"
#include "daq/recording_reader.hpp"
#include "daq/recording_writer.hpp"
#include "sim/gear/sensor_record.hpp"

namespace pdrig::app {

namespace h5 = daq::h5;

namespace {

std::string model_text(const sim::SimCase& c) {
  std::string m = "lumped gear pair (Kahraman-Singh, sim/gear)";
  const std::string walls = c.flexible_body ? c.flexible_body->value("elastic_walls", std::string("rigid_part")) : "none";
  if (c.damper)
    m += std::string(" + DEM damper in the driver's cavity, co-rotating frame, ") +
         (walls == "rigid_part" ? "cavity walls following the rigid part of the FE body's elastic motion"
          : walls == "full"     ? "cavity walls deforming with the FE body's elastic motion"
                                : "rigid cavity walls") +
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

// The attributes of /simulation/run_NNNN (docs/sim-case.md): one row each, written and read
// from this one table. `when` says which runs carry the attribute: every run, runs with the
// anti-alias option (absent: point samples, the format before the option) or runs with a
// flexible body (wall_time_flexible_s marks them). `old_files_lack` rows may be missing in
// files written before they existed; the reader then keeps the default below.
enum class When { always, anti_aliased, flexible, energy_balance, wall_gamma };
using Member = std::variant<double sim::PointResult::*, long long sim::PointResult::*, int sim::PointResult::*>;
struct RunAttribute {
  const char* name;
  Member member;
  When when = When::always;
  bool old_files_lack = false;
};
const RunAttribute kRunAttributes[] = {
    {"speed_rpm", &sim::PointResult::speed_rpm},
    {"filling_rate", &sim::PointResult::filling_rate},
    {"particles", &sim::PointResult::particles},
    {"n_full", &sim::PointResult::n_full},
    {"dem_dt_s", &sim::PointResult::dem_dt_s},
    {"rayleigh_time_s", &sim::PointResult::rayleigh_time_s},
    {"stiffness_scale", &sim::PointResult::stiffness_scale},
    {"coupling_interval_s", &sim::PointResult::coupling_interval_s},
    {"load_scale", &sim::PointResult::load_scale},
    {"frozen_bed", &sim::PointResult::frozen_bed, When::always, true},
    {"anti_alias_oversampling", &sim::PointResult::anti_alias_oversampling, When::anti_aliased},
    {"energy_window_s", &sim::PointResult::energy_window_s, When::anti_aliased},
    {"dissipated_j", &sim::PointResult::dissipated_j},
    {"work_on_gear_j", &sim::PointResult::work_on_gear_j},
    {"stored_change_j", &sim::PointResult::stored_change_j},
    {"wall_time_gear_s", &sim::PointResult::wall_time_gear_s},
    {"wall_time_dem_s", &sim::PointResult::wall_time_dem_s},
    {"wall_time_total_s", &sim::PointResult::wall_time_total_s},
    {"wall_time_flexible_s", &sim::PointResult::wall_time_flexible_s, When::flexible},
    {"cavity_displacement_peak_m", &sim::PointResult::cavity_displacement_peak_m, When::flexible},
    // Files from before the elastic walls have neither: the walls followed nothing.
    {"cavity_followed_peak_m", &sim::PointResult::cavity_followed_peak_m, When::flexible, true},
    {"cavity_unfollowed_peak_m", &sim::PointResult::cavity_unfollowed_peak_m, When::flexible, true},
    {"modal_dissipated_j", &sim::PointResult::modal_dissipated_j, When::flexible},
    {"body_mass_kg", &sim::PointResult::body_mass_kg, When::flexible, true},
    {"body_inertia_kg_m2", &sim::PointResult::body_inertia_kg_m2, When::flexible, true},
    {"hub_attachment_mass_kg", &sim::PointResult::hub_attachment_mass_kg, When::flexible, true},
    {"hub_attachment_inertia_kg_m2", &sim::PointResult::hub_attachment_inertia_kg_m2, When::flexible, true},
    // output.energy_balance (docs/sim-case.md, "Energy balance"); energy_walls_work_j marks them.
    {"energy_walls_work_j", &sim::PointResult::energy_walls_work_j, When::energy_balance},
    {"energy_elastic_walls_work_j", &sim::PointResult::energy_elastic_walls_work_j, When::energy_balance},
    {"energy_gravity_work_j", &sim::PointResult::energy_gravity_work_j, When::energy_balance},
    {"energy_frame_body_work_j", &sim::PointResult::energy_frame_body_work_j, When::energy_balance},
    {"energy_dissipated_normal_j", &sim::PointResult::energy_dissipated_normal_j, When::energy_balance},
    {"energy_dissipated_friction_j", &sim::PointResult::energy_dissipated_friction_j, When::energy_balance},
    {"energy_dissipated_rolling_j", &sim::PointResult::energy_dissipated_rolling_j, When::energy_balance},
    {"energy_frame_kinetic_change_j", &sim::PointResult::energy_frame_kinetic_change_j, When::energy_balance},
    {"energy_inertial_kinetic_change_j", &sim::PointResult::energy_inertial_kinetic_change_j, When::energy_balance},
    {"energy_elastic_change_j", &sim::PointResult::energy_elastic_change_j, When::energy_balance},
    {"energy_frame_residual_j", &sim::PointResult::energy_frame_residual_j, When::energy_balance},
    {"energy_inertial_residual_j", &sim::PointResult::energy_inertial_residual_j, When::energy_balance},
    {"energy_coupling_excess_j", &sim::PointResult::energy_coupling_excess_j, When::energy_balance},
    // Runs with particles (docs/sim-case.md, "Gamma by component"); gamma_field_m_per_s2 marks
    // them (files from before have none).
    {"gamma_radial_rms", &sim::PointResult::gamma_radial_rms, When::wall_gamma},
    {"gamma_tangential_rms", &sim::PointResult::gamma_tangential_rms, When::wall_gamma},
    {"gamma_axial_rms", &sim::PointResult::gamma_axial_rms, When::wall_gamma},
    {"gamma_radial_peak", &sim::PointResult::gamma_radial_peak, When::wall_gamma},
    {"gamma_tangential_peak", &sim::PointResult::gamma_tangential_peak, When::wall_gamma},
    {"gamma_axial_peak", &sim::PointResult::gamma_axial_peak, When::wall_gamma},
    {"gamma_field_m_per_s2", &sim::PointResult::gamma_field_m_per_s2, When::wall_gamma},
    {"gamma_centrifugal_m_per_s2", &sim::PointResult::gamma_centrifugal_m_per_s2, When::wall_gamma},
    {"gamma_gravity_m_per_s2", &sim::PointResult::gamma_gravity_m_per_s2, When::wall_gamma},
    {"gamma_friction", &sim::PointResult::gamma_friction, When::wall_gamma},
    {"gamma_radius_m", &sim::PointResult::gamma_radius_m, When::wall_gamma},
};

bool carries(const sim::PointResult& r, When when) {
  switch (when) {
    case When::always: return true;
    case When::anti_aliased: return r.anti_alias_oversampling > 1;
    case When::flexible: return r.flexible;
    case When::energy_balance: return r.energy_balance;
    case When::wall_gamma: return r.wall_gamma;
  }
  return false;
}

void write_run_attributes(hid_t rg, const sim::PointResult& r) {
  for (const RunAttribute& a : kRunAttributes) {
    if (!carries(r, a.when)) continue;
    std::visit([&](auto m) {
      using T = std::remove_cvref_t<decltype(r.*m)>;
      if constexpr (std::is_same_v<T, double>) h5::write_attr(rg, a.name, r.*m);
      else h5::write_attr(rg, a.name, static_cast<std::int64_t>(r.*m));
    }, a.member);
  }
  // Derived, for readers of the file; not read back (PointResult computes it).
  h5::write_attr(rg, "dissipated_power_w", r.dissipated_power_w());
}

void read_run_attributes(hid_t rg, sim::PointResult& r, const std::string& where) {
  r.anti_alias_oversampling = 1;
  if (h5::has_attr(rg, "anti_alias_oversampling"))
    r.anti_alias_oversampling = static_cast<int>(h5::read_attr_int(rg, "anti_alias_oversampling", where));
  r.flexible = h5::has_attr(rg, "wall_time_flexible_s");
  r.energy_balance = h5::has_attr(rg, "energy_walls_work_j");
  r.wall_gamma = h5::has_attr(rg, "gamma_field_m_per_s2");
  for (const RunAttribute& a : kRunAttributes) {
    if (!carries(r, a.when) || (a.old_files_lack && !h5::has_attr(rg, a.name))) continue;
    std::visit([&](auto m) {
      using T = std::remove_cvref_t<decltype(r.*m)>;
      if constexpr (std::is_same_v<T, double>) r.*m = h5::read_attr_double(rg, a.name, where);
      else r.*m = static_cast<T>(h5::read_attr_int(rg, a.name, where));
    }, a.member);
  }
  if (r.flexible && !h5::has_attr(rg, "cavity_unfollowed_peak_m")) r.cavity_unfollowed_peak_m = r.cavity_displacement_peak_m;
}

/// The /simulation/run_NNNN attribute naming sensor `id`'s run: "sim-bearing-cap" -> "bearing_cap_run".
std::string sensor_run_attribute(std::string_view id) {
  std::string a(id.substr(id.rfind("sim-", 0) == 0 ? 4 : 0));
  for (char& ch : a)
    if (ch == '-') ch = '_';
  return a + "_run";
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
    write_run_attributes(rg, r);
    // Sensor k's runs are k * points + i (write_sim_session).
    for (std::size_t k = 0; k < r.sensors.size(); ++k)
      h5::write_attr(rg, sensor_run_attribute(r.sensors[k].id).c_str(), static_cast<std::int64_t>(k * points.size() + i));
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
                "coupling %.3g s; %.3g s recorded%s, damper dissipates %.4g W; wall %.1f s (gear %.1f s, DEM %.1f s)\n",
                point_label(r.speed_rpm, r.filling_rate).c_str(), r.particles, r.n_full, r.load_scale, r.dem_dt_s,
                r.rayleigh_time_s, r.stiffness_scale, r.coupling_interval_s, r.duration_s(),
                r.frozen_bed ? " with the bed FROZEN (glued after the warm-up: added mass only)" : "",
                r.dissipated_power_w(),
                r.wall_time_total_s, r.wall_time_gear_s, r.wall_time_dem_s);
  }
  if (r.flexible)
    std::printf("    flexible body: %.1f s wall, peak elastic cavity-wall displacement %.3g um (DEM walls follow "
                "%.3g um, not %.3g um), modal damping %.3g J\n",
                r.wall_time_flexible_s, r.cavity_displacement_peak_m * 1e6, r.cavity_followed_peak_m * 1e6,
                r.cavity_unfollowed_peak_m * 1e6, r.modal_dissipated_j);
  if (r.wall_gamma)
    std::printf("    Gamma from the cavity wall, RMS / peak: radial %.3g / %.3g, tangential %.3g / %.3g, axial %.3g / %.3g "
                "(field %.4g m/s^2 = %.4g centrifugal - %.3g gravity, friction %.3g)\n",
                r.gamma_radial_rms, r.gamma_radial_peak, r.gamma_tangential_rms, r.gamma_tangential_peak, r.gamma_axial_rms,
                r.gamma_axial_peak, r.gamma_field_m_per_s2, r.gamma_centrifugal_m_per_s2, r.gamma_gravity_m_per_s2,
                r.gamma_friction);
  if (r.energy_balance)
    std::printf("    energy [J]: walls' work %.4g + gravity %.4g = dissipated %.4g + kinetic %.4g + elastic %.4g "
                "(residual %.3g); frame: body work %.4g (residual %.3g); the gear gave %.4g (coupling excess %.3g)\n",
                r.energy_walls_work_j, r.energy_gravity_work_j, r.dissipated_j, r.energy_inertial_kinetic_change_j,
                r.energy_elastic_change_j, r.energy_inertial_residual_j, r.energy_frame_body_work_j,
                r.energy_frame_residual_j, -r.work_on_gear_j, r.energy_coupling_excess_j);
  if (r.energy_balance) {
    // With an FE body the cavity walls also move by the body's elastic motion, whose work on
    // the particles the gear-fixed frame's balance holds (as body work, or the deforming
    // walls' work) and the inertial one does not (docs/sim-case.md): there the frame's
    // residual is the DEM's error. A contact begun deep shows in both (docs/study.md).
    const double residual = r.flexible ? r.energy_frame_residual_j : r.energy_inertial_residual_j;
    const std::string warning = energy_balance_warning(point_label(r.speed_rpm, r.filling_rate), residual,
                                                       r.dissipated_j, r.dem_dt_s, r.rayleigh_time_s);
    if (!warning.empty()) std::fprintf(stderr, "pdrig sim: %s\n", warning.c_str());
  }
  // The lumped driver is the hub's rigid mass M_rr; the FE body holds the blank only, so
  // the comparison adds what the case states moves rigidly with the hub and is not meshed
  // (flexible_body.hub_attachment: a shaft's share, a flange; docs/flexible-body.md).
  auto differs = [](double a, double b) { return std::abs(a - b) > 0.05 * std::max(std::abs(a), std::abs(b)); };
  const double rigid_mass_kg = r.body_mass_kg + r.hub_attachment_mass_kg;
  const double rigid_inertia_kg_m2 = r.body_inertia_kg_m2 + r.hub_attachment_inertia_kg_m2;
  if (r.flexible && r.driver_mass_kg > 0 &&
      (differs(rigid_mass_kg, r.driver_mass_kg) || differs(rigid_inertia_kg_m2, r.driver_inertia_kg_m2)))
    std::printf("    warning: the lumped driver (gear_pair.driver: %.4g kg, %.4g kg m^2) differs by more than 5 %% from "
                "the FE body (%.4g kg, %.4g kg m^2) with its hub attachment (flexible_body.hub_attachment: %.4g kg, "
                "%.4g kg m^2); they describe the same gear\n",
                r.driver_mass_kg, r.driver_inertia_kg_m2, r.body_mass_kg, r.body_inertia_kg_m2, r.hub_attachment_mass_kg,
                r.hub_attachment_inertia_kg_m2);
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
  // One sensor per simulated series, in the points' order (docs/sim-case.md, "Sensors"):
  // the bearing-cap accelerometer through the housing (what the bench measures; pdrig
  // compare pairs it by default), then the gear centre (the paper's simulated quantity).
  // Runs: every point's run of the first sensor, then every point's run of the next, ...
  std::vector<daq::SensorInfo> sensors;
  for (const auto& series : points.front().sensors) {
    daq::SensorInfo si;
    si.id = series.id;
    si.location = series.location;
    si.sample_rate_hz = rate;
    si.axes = {"x", "y", "z"};
    si.unit = "m/s^2";
    si.axis_mapping = series.axis_mapping;
    si.t0_utc_ns = s.start_utc_ns;
    sensors.push_back(std::move(si));
  }

  // The recording writer is atomic by itself; the /simulation group is added before
  // the final rename so that the target never exists without it.
  const std::filesystem::path partial = target.parent_path() / ("." + target.filename().string() + ".sim-partial");
  std::error_code ec;
  std::filesystem::remove(partial, ec);
  try {
    {
      daq::RecordingWriter w(partial, s);
      for (const auto& p : points) {
        if (p.sample_rate_hz != rate)
          throw std::invalid_argument("simulated session " + target.string() + ": points at different sample rates");
        if (p.sensors.size() != sensors.size())
          throw std::invalid_argument("simulated session " + target.string() + ": points with different sensors");
        for (std::size_t k = 0; k < sensors.size(); ++k)
          if (p.sensors[k].id != sensors[k].id)
            throw std::invalid_argument("simulated session " + target.string() + ": points with different sensors");
      }
      std::vector<std::size_t> index;
      for (const auto& sensor : sensors) index.push_back(w.add_sensor(sensor));
      for (std::size_t k = 0; k < sensors.size(); ++k) {
        const std::size_t si = index[k];
        for (const auto& p : points) {
          daq::RunInfo run;
          run.label = point_label(p.speed_rpm, p.filling_rate);
          run.sensor_id = sensors[k].id;
          run.speed_rpm = p.speed_rpm;
          run.filling_rate = p.filling_rate;
          run.first_sample = w.frames(si);
          w.append(si, p.sensors[k].xyz);
          run.sample_count = w.frames(si) - run.first_sample;
          run.start_utc_ns = s.start_utc_ns + static_cast<std::int64_t>(run.first_sample / rate * 1e9);
          w.add_run(run);
        }
      }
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
    read_run_attributes(rg, r, where);
    r.damper_force_n = read_dataset(rg, "damper_force_n", name);
    r.damper_torque_n_m = read_dataset(rg, "damper_torque_n_m", name);
    r.bearing_force_n = read_dataset(rg, "bearing_force_n", name);
    auto read_run = [&](std::size_t ri) {
      if (ri >= s.runs.size()) throw config::ConfigError(where + ": names run " + std::to_string(ri) + ", which is missing");
      const auto& run = s.runs[ri];
      const auto& sensor = s.sensors.at(reader.sensor_index(run.sensor_id));
      r.sample_rate_hz = sensor.sample_rate_hz;
      sim::gear::SensorSeries series{sensor.id, sensor.location, sensor.axis_mapping, {}};
      std::vector<float>& samples = series.xyz;
      samples.resize(static_cast<std::size_t>(run.sample_count) * 3);
      auto src = reader.open_run(ri);
      std::size_t got = 0;
      while (got < static_cast<std::size_t>(run.sample_count)) {
        const std::size_t n = src->read(std::span<float>(samples).subspan(got * 3));
        if (n == 0) break;
        got += n;
      }
      if (got != static_cast<std::size_t>(run.sample_count)) throw config::ConfigError(where + ": run samples truncated");
      r.sensors.push_back(std::move(series));
    };
    // Each simulated sensor's run, in session order; files from before the bearing-cap
    // sensor name no runs and hold the gear centre's run i.
    bool named = false;
    for (const auto& model : sim::gear::sensor_models()) {
      const std::string attr = sensor_run_attribute(model.id);
      if (!h5::has_attr(rg, attr.c_str())) continue;
      named = true;
      read_run(static_cast<std::size_t>(h5::read_attr_int(rg, attr.c_str(), where)));
    }
    if (!named) read_run(i);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace pdrig::app
