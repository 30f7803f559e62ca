// pdrig sim: runs a simulation case and writes a simulated session in the recording
// format of measured ones (source = simulated), one run per speed and filling rate.
// Runs at filling rate 0 are the gear pair alone; runs with particles couple the gear
// model with the DEM damper in the driver's cavity (sim/coupling). Per-run damper
// figures (force, energies, DEM settings) go to the /simulation group of the file.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "config/version.hpp"
#include "daq/recording_writer.hpp"
#include "daq/hdf5_handle.hpp"
#include "sim/coupling/coupled_simulation.hpp"
#include "sim/coupling/dem_damper.hpp"
#include "sim/gear/gear_case.hpp"
#include "sim/gear/gear_response.hpp"

namespace pdrig::app {

namespace {

/// Damper figures of one run, stored in /simulation/run_NNNN next to the session.
struct RunFigures {
  double speed_rpm = 0, filling_rate = 0;
  std::vector<double> damper_force_n, damper_torque_n_m;
  double dissipated_j = 0, work_on_gear_j = 0;
  long long particles = 0, n_full = 0;
  double dt_s = 0, rayleigh_time_s = 0, stiffness_scale = 1, coupling_interval_s = 0;
  double gear_wall_s = 0, dem_wall_s = 0;
  double load_scale = 1;
};

void write_simulation_group(const std::string& file, const std::string& case_file,
                            const std::vector<RunFigures>& figs, double rate_hz) {
  namespace h5 = daq::h5;
  h5::Handle f(h5::check(H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), file, "reopen"), H5Fclose);
  h5::Handle g = h5::create_group(f, "simulation", file);
  h5::write_attr(g, "case_file", case_file);
  h5::write_attr(g, "model", std::string("lumped gear pair (Kahraman-Singh, sim/gear) + DEM damper in the driver's "
                                         "cavity, co-rotating frame, rigid cavity walls (sim/coupling)"));
  for (std::size_t i = 0; i < figs.size(); ++i) {
    const RunFigures& r = figs[i];
    char name[32];
    std::snprintf(name, sizeof name, "run_%04zu", i);
    h5::Handle rg = h5::create_group(g, name, file);
    h5::write_attr(rg, "speed_rpm", r.speed_rpm);
    h5::write_attr(rg, "filling_rate", r.filling_rate);
    h5::write_attr(rg, "particles", static_cast<std::int64_t>(r.particles));
    h5::write_attr(rg, "n_full", static_cast<std::int64_t>(r.n_full));
    h5::write_attr(rg, "dem_dt_s", r.dt_s);
    h5::write_attr(rg, "rayleigh_time_s", r.rayleigh_time_s);
    h5::write_attr(rg, "stiffness_scale", r.stiffness_scale);
    h5::write_attr(rg, "coupling_interval_s", r.coupling_interval_s);
    h5::write_attr(rg, "load_scale", r.load_scale);
    h5::write_attr(rg, "dissipated_j", r.dissipated_j);
    h5::write_attr(rg, "work_on_gear_j", r.work_on_gear_j);
    h5::write_attr(rg, "wall_time_gear_s", r.gear_wall_s);
    h5::write_attr(rg, "wall_time_dem_s", r.dem_wall_s);
    if (r.damper_force_n.empty()) continue;
    hsize_t dims[2] = {r.damper_force_n.size() / 2, 2};
    h5::Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
    h5::Handle ds(h5::check(H5Dcreate2(rg, "damper_force_n", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                            file, "create damper_force_n"), H5Dclose);
    H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, r.damper_force_n.data());
    h5::write_attr(ds, "unit", std::string("N"));
    h5::write_attr(ds, "axis", std::string("x,y"));
    h5::write_attr(ds, "sample_rate_hz", rate_hz);
    hsize_t n = r.damper_torque_n_m.size();
    h5::Handle tspace(H5Screate_simple(1, &n, nullptr), H5Sclose);
    h5::Handle ts(h5::check(H5Dcreate2(rg, "damper_torque_n_m", H5T_IEEE_F64LE, tspace, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                            file, "create damper_torque_n_m"), H5Dclose);
    H5Dwrite(ts, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, r.damper_torque_n_m.data());
    h5::write_attr(ts, "unit", std::string("N m"));
    h5::write_attr(ts, "sample_rate_hz", rate_hz);
  }
}

}  // namespace

int run_sim(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig sim --config CASE.json [--speed-rpm N[,N...]] [--fill F[,F...]] --out SIM.h5\n\n"
      "Simulates the case's gear pair (lumped Kahraman-Singh model: time-varying mesh\n"
      "stiffness, transmission error, backlash, bearings) and writes the three-axis\n"
      "acceleration of the sensor gear's centre as a simulated session, one run per speed\n"
      "and filling rate. With a \"damper\" object in the case, runs with particles couple\n"
      "the gear model with the DEM particle damper (rigid cavity walls). Examples:\n"
      "  pdrig sim --config config/sim/gear-baseline.json --out sim.h5\n"
      "  pdrig sim --config config/sim/quick.json --fill 0,0.88 --speed-rpm 300 --out sim.h5";
  po::options_description opts;
  opts.add_options()
    ("config", po::value<std::string>(), "simulation case (JSON, docs/sim-case.md)")
    ("speed-rpm", po::value<std::string>(), "driver speeds [rpm], overriding the case's runs.speeds_rpm")
    ("fill", po::value<std::string>(), "filling rates (fraction or %), overriding runs.filling_rates")
    ("out,o", po::value<std::string>(), "output session (.h5)")
    ("quiet,q", po::bool_switch(), "no progress output");
  auto vm = parse(argc, argv, usage, opts, {});
  if (!vm) return 0;
  if (!vm->count("config")) throw config::ConfigError("--config CASE.json is required");
  if (!vm->count("out")) throw config::ConfigError("--out SIM.h5 is required");

  const std::string case_file = (*vm)["config"].as<std::string>();
  config::Params root = config::Params::load_file(case_file);
  config::Params info = root.child("case");
  const std::string name = info.text("name");
  const std::string description = info.text_or("description", "");
  info.finish();
  config::Params out_p = root.child("output");
  sim::gear::GearResponseOptions ro;
  ro.sample_rate_hz = out_p.positive("sample_rate_hz");
  ro.duration_s = out_p.positive("duration_s");
  ro.warmup_revolutions = out_p.number_in("warmup_revolutions", 0, 1e4);
  ro.sensor_gear = out_p.choice("sensor_gear", {"driver", "driven"}) == "driver" ? 1 : 2;
  const std::string location = out_p.text_or("location", "gear centre (simulated)");
  out_p.finish();
  config::Params runs_p = root.child("runs");
  std::vector<double> speeds = runs_p.numbers("speeds_rpm");
  std::vector<double> fills = runs_p.numbers("filling_rates");
  runs_p.finish();
  if (vm->count("speed-rpm")) speeds = number_list((*vm)["speed-rpm"].as<std::string>(), "--speed-rpm");
  if (vm->count("fill")) {
    fills.clear();
    for (const auto& f : split_list((*vm)["fill"].as<std::string>(), "--fill")) fills.push_back(parse_fill(f, "--fill"));
  }
  std::optional<nlohmann::json> damper_json;
  int dem_steps = 0;
  double cavity_length_m = 0;
  if (root.has("damper")) {
    (void)root.optional_child("damper");  // marks it used; validated per run by the DEM loader
    std::ifstream in(case_file);
    damper_json = nlohmann::json::parse(in)["damper"];
    config::Params c = root.child("coupling");
    dem_steps = static_cast<int>(c.integer_in("dem_steps_per_interval", 1, 100000));
    cavity_length_m = c.positive("cavity_length_m");
    c.finish();
  }
  for (double f : fills)
    if (f != 0 && !damper_json)
      throw config::ConfigError(case_file + ": filling rate " + std::to_string(f) +
                                ": the case has no \"damper\" object (particles need the DEM coupling); "
                                "simulate the no-particle baseline with --fill 0");
  config::Params gear_p = root.child("gear_pair");
  // Validate the gear pair once before running anything.
  for (double s : speeds)
    if (!(s > 0)) throw config::ConfigError("speed " + std::to_string(s) + " rpm: must be > 0");
  (void)sim::gear::load_gear_pair(gear_p, speeds.at(0));
  root.finish();

  daq::SessionInfo s;
  s.session_id = name;
  s.description = "SIMULATED by pdrig sim (" + case_file + "): " + description;
  s.source = "simulated";
  s.software_version = config::software_version;
  s.start_utc_ns = daq::utc_now_ns();
  daq::SensorInfo sensor;
  sensor.id = "sim-gear-centre";
  sensor.location = location;
  sensor.sample_rate_hz = ro.sample_rate_hz;
  sensor.axes = {"x", "y", "z"};
  sensor.unit = "m/s^2";
  sensor.axis_mapping = "x=across line of action,y=along line of action,z=axial";
  sensor.t0_utc_ns = s.start_utc_ns;

  const std::string out = (*vm)["out"].as<std::string>();
  std::unique_ptr<daq::RecordingWriter> w;
  std::size_t si = 0;
  Progress progress(!(*vm)["quiet"].as<bool>());
  const auto wall0 = std::chrono::steady_clock::now();
  std::size_t index = 0;
  std::vector<RunFigures> figures;
  for (double rpm : speeds) {
    sim::gear::GearPairParams gp = sim::gear::load_gear_pair(gear_p, rpm);
    if (!w) {
      s.rig = {name, gp.geometry.driver_teeth, gp.geometry.driven_teeth};
      w = std::make_unique<daq::RecordingWriter>(out, s);
      si = w->add_sensor(sensor);
    }
    sim::gear::GearPairModel model(gp);
    for (double phi : fills) {
      ++index;
      auto show = [&](double t, double total) {
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        char line[200];
        std::snprintf(line, sizeof line, "run %zu/%zu (%g rpm, fill %g %%): %.3f / %.3f s simulated, %.1f s wall",
                      index, speeds.size() * fills.size(), rpm, phi * 100, t, total, wall);
        progress.update(line);
      };
      sim::gear::GearResponse resp;
      RunFigures fig;
      fig.speed_rpm = rpm;
      fig.filling_rate = phi;
      if (phi == 0) {
        resp = sim::gear::simulate_gear_response(model, ro, show);
      } else {
        auto setup = sim::coupling::make_dem_damper(*damper_json, case_file, std::filesystem::path(case_file).parent_path(),
                                                    rpm, phi, 1.0 / ro.sample_rate_hz, dem_steps, cavity_length_m);
        sim::coupling::CoupledOptions co;
        co.coupling_interval_s = setup.coupling_interval_s;
        co.sample_rate_hz = ro.sample_rate_hz;
        co.duration_s = ro.duration_s;
        co.warmup_s = ro.warmup_revolutions * 60.0 / rpm;
        co.sensor_gear = ro.sensor_gear;
        co.rtol = ro.rtol;
        auto cr = sim::coupling::run_coupled(model, *setup.damper, co, show);
        resp.acceleration_xyz = std::move(cr.acceleration_xyz);
        fig.damper_force_n = std::move(cr.damper_force_n);
        fig.damper_torque_n_m = std::move(cr.damper_torque_n_m);
        fig.dissipated_j = cr.dissipated_j;
        fig.work_on_gear_j = cr.work_on_gear_j;
        fig.particles = setup.particles;
        fig.n_full = setup.n_full;
        fig.dt_s = setup.dt_s;
        fig.rayleigh_time_s = setup.rayleigh_time_s;
        fig.stiffness_scale = setup.stiffness_scale;
        fig.coupling_interval_s = setup.coupling_interval_s;
        fig.load_scale = setup.load_scale;
        fig.gear_wall_s = cr.gear_seconds;
        fig.dem_wall_s = cr.damper_seconds;
        progress.done();
        std::printf("  %g rpm, fill %g %%: %lld particles (N_full %lld, load x %.3g), DEM dt %.3g s (T_R %.3g s, stiffness x %g), "
                    "coupling %.3g s; dissipated %.4g W; wall time gear %.1f s, DEM %.1f s\n",
                    rpm, phi * 100, fig.particles, fig.n_full, fig.load_scale, fig.dt_s, fig.rayleigh_time_s, fig.stiffness_scale,
                    fig.coupling_interval_s, fig.dissipated_j / ro.duration_s, fig.gear_wall_s, fig.dem_wall_s);
      }
      figures.push_back(std::move(fig));
      daq::RunInfo run;
      char label[64];
      std::snprintf(label, sizeof label, "%.0frpm-%.0f%%", rpm, phi * 100);
      run.label = label;
      run.sensor_id = sensor.id;
      run.speed_rpm = rpm;
      run.filling_rate = phi;
      run.first_sample = w->frames(si);
      w->append(si, resp.acceleration_xyz);
      run.sample_count = w->frames(si) - run.first_sample;
      run.start_utc_ns = s.start_utc_ns + static_cast<std::int64_t>(run.first_sample / ro.sample_rate_hz * 1e9);
      w->add_run(run);
    }
  }
  w->commit();
  progress.done();
  write_simulation_group(out, case_file, figures, ro.sample_rate_hz);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf("wrote %s: %zu simulated run(s) of %.3g s at %g Hz in %.1f s wall (%.3g s wall per simulated s)\n",
              out.c_str(), index, ro.duration_s, ro.sample_rate_hz, wall, wall / (index * ro.duration_s));
  return 0;
}

const Registration register_sim{{"sim", "simulate a case (gear pair today) into a simulated session", &run_sim}};

}  // namespace pdrig::app
