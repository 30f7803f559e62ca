#include "app/bed_response_output.hpp"

#include <hdf5.h>

#include <cmath>
#include <cstdio>

#include "daq/hdf5_handle.hpp"
#include "daq/vocabulary/json_number.hpp"
#include "daq/vocabulary/sample_source.hpp"  // FormatError

namespace pdrig::app {

namespace h5 = daq::h5;

namespace {

// Scalar figures of a point: name, value, unit (HDF5 attributes and JSON members alike).
struct Figure {
  const char* name;
  double value;
};

std::vector<Figure> point_figures(const sim::bed::BedResponsePoint& p) {
  const auto& o = p.options;
  return {{"speed_rpm", o.speed_rpm},
          {"band_lo_hz", o.band_lo_hz},
          {"band_hi_hz", o.band_hi_hz},
          {"level_m_per_s2", o.level_m_per_s2},
          {"record_s", p.record_s},
          {"periods", static_cast<double>(o.periods)},
          {"seed", static_cast<double>(o.seed)},
          {"sample_rate_hz", p.sample_rate_hz},
          {"frequency_resolution_hz", p.frequency_resolution_hz},
          {"warmup_s", p.warmup_s},
          {"transient_s", p.transient_s},
          {"bed_mass_kg", p.bed_mass_kg},
          {"dissipated_power_w", p.dissipated_power_w},
          {"wall_power_w", p.wall_power_w},
          {"spectral_power_w", p.spectral_power_w},
          {"centrifugal_field_m_per_s2", p.centrifugal_field_m_per_s2},
          {"cavity_axis_radius_m", p.cavity_axis_radius_m},
          {"particles", static_cast<double>(p.particles)},
          {"n_full", static_cast<double>(p.n_full)},
          {"dt_s", p.dt_s},
          {"record_step_divisor", static_cast<double>(o.record_step_divisor)},
          {"rayleigh_time_s", p.rayleigh_time_s},
          {"stiffness_scale", p.stiffness_scale},
          {"load_scale", p.load_scale},
          {"coupling_interval_s", p.coupling_interval_s},
          {"dem_steps", static_cast<double>(p.dem_steps)},
          {"wall_time_s", p.wall_time_s}};
}

std::vector<Figure> energy_figures(const sim::bed::BedEnergyBalance& e) {
  return {{"wall_work_j", e.wall_work_j},
          {"gravity_work_j", e.gravity_work_j},
          {"euler_work_j", e.euler_work_j},
          {"dissipated_j", e.dissipated_j},
          {"dissipated_normal_j", e.dissipated_normal_j},
          {"dissipated_friction_j", e.dissipated_friction_j},
          {"dissipated_rolling_j", e.dissipated_rolling_j},
          {"kinetic_change_j", e.kinetic_change_j},
          {"elastic_change_j", e.elastic_change_j},
          {"centrifugal_potential_change_j", e.centrifugal_potential_change_j},
          {"residual_j", e.residual_j},
          {"residual_fraction", e.residual_fraction()},
          {"engine_residual_j", e.engine_residual_j}};
}

bool is_count(const char* name) {
  const std::string n = name;
  return n == "particles" || n == "n_full" || n == "dem_steps" || n == "periods" || n == "seed" ||
         n == "record_step_divisor";
}

std::string point_name(std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "point_%04zu", i);
  return name;
}

void write_point(hid_t file, std::size_t i, const sim::bed::BedResponsePoint& p, const std::string& ctx) {
  h5::Handle g = h5::create_group(file, point_name(i), ctx);
  const std::string where = ctx + ": " + point_name(i);
  for (const Figure& f : point_figures(p)) {
    if (is_count(f.name)) h5::write_attr(g, f.name, static_cast<std::int64_t>(std::llround(f.value)));
    else h5::write_attr(g, f.name, f.value);
  }
  if (p.options.filling_rate) h5::write_attr(g, "filling_rate", *p.options.filling_rate);
  h5::write_attr(g, "particles_as_given", static_cast<std::int64_t>(p.options.filling_rate ? 0 : 1));
  h5::write_attr(g, "direction", std::string(sim::bed::direction_name(p.options.direction)));
  h5::write_attr(g, "frozen", static_cast<std::int64_t>(p.options.frozen ? 1 : 0));
  const hsize_t lines = p.frequency_hz.size(), samples = p.force_n.size();
  h5::write_double_dataset(g, "frequency_hz", p.frequency_hz, {lines}, "Hz", where);
  h5::write_double_dataset(g, "effective_mass_real_kg", p.effective_mass_real_kg, {lines}, "kg", where);
  h5::write_double_dataset(g, "effective_mass_imag_kg", p.effective_mass_imag_kg, {lines}, "kg", where);
  h5::write_double_dataset(g, "coherence", p.coherence, {lines}, "1", where);
  h5::write_double_dataset(g, "direction_frame", {p.direction_frame.begin(), p.direction_frame.end()}, {3}, "1", where);
  h5::write_double_dataset(g, "acceleration_m_per_s2", p.acceleration_m_per_s2, {samples}, "m/s^2", where);
  h5::write_double_dataset(g, "force_n", p.force_n, {samples}, "N", where);
  h5::Handle eg = h5::create_group(g, "energy_balance", where);
  for (const Figure& f : energy_figures(p.energy)) h5::write_attr(eg, f.name, f.value);
}

}  // namespace

void write_bed_response(const std::filesystem::path& target, const sim::SimCase& c,
                        const std::vector<sim::bed::BedResponsePoint>& points, const std::string& command_line) {
  h5::quiet_errors();
  std::string hidden = ".";  // appended, not concatenated: GCC 12's -Wrestrict misfires on "." + s + "..."
  hidden += target.filename().string();
  hidden += ".partial";
  const std::filesystem::path tmp = target.parent_path() / hidden;
  const std::string ctx = target.string();
  try {
    {
      h5::Handle f(h5::check(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), ctx, "create file"),
                   H5Fclose);
      h5::write_attr(f, "pdrig_kind", std::string("bed_response"));
      h5::write_attr(f, "case_file", c.file);
      h5::write_attr(f, "case_text", c.text);
      h5::write_attr(f, "command_line", command_line);
      h5::write_attr(f, "points", static_cast<std::int64_t>(points.size()));
      for (std::size_t i = 0; i < points.size(); ++i) write_point(f, i, points[i], ctx);
    }
    std::filesystem::rename(tmp, target);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

nlohmann::json bed_response_json(const sim::bed::BedResponsePoint& p) {
  nlohmann::json j;
  for (const Figure& f : point_figures(p)) j[f.name] = is_count(f.name) ? nlohmann::json(std::llround(f.value)) : daq::json_number(f.value);
  j["filling_rate"] = daq::json_number(p.options.filling_rate);
  j["direction"] = sim::bed::direction_name(p.options.direction);
  j["frozen"] = p.options.frozen;
  nlohmann::json e;
  for (const Figure& f : energy_figures(p.energy)) e[f.name] = daq::json_number(f.value);
  j["energy_balance"] = e;
  auto arr = [](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(daq::json_number(x));
    return a;
  };
  j["frequency_hz"] = arr(p.frequency_hz);
  j["effective_mass_real_kg"] = arr(p.effective_mass_real_kg);
  j["effective_mass_imag_kg"] = arr(p.effective_mass_imag_kg);
  j["coherence"] = arr(p.coherence);
  j["direction_frame"] = arr({p.direction_frame.begin(), p.direction_frame.end()});
  return j;
}

}  // namespace pdrig::app
