// pdrig sim: runs a simulation case and writes a simulated session in the recording
// format of measured ones (source = simulated), one run per speed and filling rate.
// Today the case is the gear pair alone (the no-particle baseline); filling rates
// > 0 need the DEM-FEM coupling (issue 6) and are refused with a clear message.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "config/version.hpp"
#include "daq/recording_writer.hpp"
#include "sim/gear/gear_case.hpp"
#include "sim/gear/gear_response.hpp"

namespace pdrig::app {

int run_sim(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig sim --config CASE.json [--speed-rpm N[,N...]] [--fill F[,F...]] --out SIM.h5\n\n"
      "Simulates the case's gear pair (lumped Kahraman-Singh model: time-varying mesh\n"
      "stiffness, transmission error, backlash, bearings) and writes the three-axis\n"
      "acceleration of the sensor gear's centre as a simulated session, one run per speed\n"
      "and filling rate. Filling rates > 0 (particles) need the DEM-FEM coupling, which\n"
      "is not available yet. Example:\n"
      "  pdrig sim --config config/sim/gear-baseline.json --out sim.h5";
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
  for (double f : fills)
    if (f != 0)
      throw config::ConfigError(case_file + ": filling rate " + std::to_string(f) +
                                ": particle damping needs the DEM-FEM coupling (issue 6), not available yet; "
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
      auto resp = sim::gear::simulate_gear_response(model, ro, [&](double t, double total) {
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        char line[160];
        std::snprintf(line, sizeof line, "run %zu/%zu (%g rpm, fill %g %%): %.3f / %.3f s simulated, %.1f s wall",
                      index, speeds.size() * fills.size(), rpm, phi * 100, t, total, wall);
        progress.update(line);
      });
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
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf("wrote %s: %zu simulated run(s) of %.3g s at %g Hz in %.1f s wall (%.3g s wall per simulated s)\n",
              out.c_str(), index, ro.duration_s, ro.sample_rate_hz, wall, wall / (index * ro.duration_s));
  return 0;
}

const Registration register_sim{{"sim", "simulate a case (gear pair today) into a simulated session", &run_sim}};

}  // namespace pdrig::app
