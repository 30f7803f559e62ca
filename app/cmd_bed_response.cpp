// pdrig bed-response: the particle bed's own dynamics, its effective mass M(f) on a
// prescribed broadband wall acceleration in the gear-fixed frame (sim/bed/bed_response.hpp,
// docs/bed-response.md). Parses options, checks every point before the first runs (nothing
// is written on bad input), runs the points one after another, writes one HDF5 file.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

#include "app/bed_response_output.hpp"
#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/energy_balance_warning.hpp"
#include "app/progress.hpp"
#include "config/value_text.hpp"
#include "sim/bed/bed_response.hpp"
#include "sim/case/sim_case.hpp"

namespace pdrig::app {

namespace {

// Progress of one point: a redrawn line on a terminal; otherwise (a log) a line a minute.
class PointProgress {
 public:
  PointProgress(bool enabled, std::string label) : line_(enabled), log_(enabled && !isatty(fileno(stderr))), label_(std::move(label)) {}
  void operator()(double t, double total) {
    const auto now = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(now - t0_).count();
    char text[200];
    std::snprintf(text, sizeof text, "bed-response: %s: %.4g of %.4g s simulated, %.0f s wall", label_.c_str(), t, total, wall);
    line_.update(text);
    if (log_ && now - last_ >= std::chrono::seconds(60)) {
      last_ = now;
      std::fprintf(stderr, "%s\n", text);
    }
  }
  void done() { line_.done(); }

 private:
  Progress line_;
  bool log_;
  std::string label_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now(), last_ = t0_;
};

std::string point_label(const sim::bed::BedResponseOptions& o) {
  char text[120];
  if (o.filling_rate)
    std::snprintf(text, sizeof text, "%grpm-%g%%-%s", o.speed_rpm, *o.filling_rate * 100, sim::bed::direction_name(o.direction));
  else
    std::snprintf(text, sizeof text, "%grpm-as-given-%s", o.speed_rpm, sim::bed::direction_name(o.direction));
  return text;
}

}  // namespace

int run_bed_response(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig bed-response --config CASE [--speed-rpm LIST] [--fill LIST]\n"
      "                          [--direction radial|tangential|axial] [--band LO:HI] [--level-m-s2 A]\n"
      "                          [--duration-s T] [--threads N] [--set KEY=VALUE ...] --out FILE.h5 [--json]\n\n"
      "The particle bed's own dynamics: the case's damper (cavity walls, particles, materials,\n"
      "stiffness scale) in the gear-fixed frame at each speed (centrifugal field, Coriolis,\n"
      "gravity turning once per revolution), its cavity wall given a prescribed broadband\n"
      "translational acceleration (random-phase multisine, RMS A, flat over the band) along one\n"
      "gear-fixed direction (radial: from the gear axis to the cavity axis). Per point (speed,\n"
      "fill, direction): the effective mass M(f) = F(f) / a(f) of the bed (H1 of the force of\n"
      "the wall on the bed over the wall's acceleration, with its coherence), the bed mass, the\n"
      "mean dissipated power and the energy balance. The bed settles for the case's\n"
      "output.warmup_revolutions first; one multisine period is discarded as transient.\n"
      "Layout and units: docs/bed-response.md.\n"
      "Example (the paper slice at E/1000, 300 rpm, 88 %):\n"
      "  pdrig bed-response --config config/sim/paper-rig-calibrated.json \\\n"
      "    --set 'damper.periodic_z_m=[0,0.0058]' --set damper.walls.length_m=0.0058 \\\n"
      "    --set damper.walls.caps=false --set damper.walls.axial_divisions=2 \\\n"
      "    --set damper.stiffness_scale=0.001 --speed-rpm 300 --fill 88% --out bed.h5";
  po::options_description opts;
  opts.add_options()
    ("config", po::value<std::string>(), "simulation case with a damper (JSON, docs/sim-case.md)")
    ("set", po::value<std::vector<std::string>>()->composing(),
     "override a case value, KEY.PATH=JSON (repeatable), e.g. --set damper.stiffness_scale=0.01")
    ("speed-rpm", po::value<std::string>(), "driver speeds [rpm], comma list; default: the case's runs.speeds_rpm")
    ("fill", po::value<std::string>(),
     "filling rates (fraction or %), comma list; default: the case's particles as given (any particles.source)")
    ("direction", po::value<std::string>()->default_value("radial"),
     "radial | tangential | axial (gear-fixed), or a comma list of them")
    ("band", po::value<std::string>(), "excited band LO:HI [Hz] inside (0, Nyquist); default: 2 % to 95 % of Nyquist")
    ("level-m-s2", po::value<double>()->default_value(10.0), "RMS wall acceleration A [m/s^2]")
    ("duration-s", po::value<double>(), "recorded duration T [s]; default: the case's recorded duration at the speed")
    ("periods", po::value<int>()->default_value(4), "multisine periods in the record (H1 averages, >= 2)")
    ("seed", po::value<unsigned long long>()->default_value(1), "seed of the multisine's phases")
    ("frozen", po::bool_switch(), "glue the particles after the warm-up: a rigid bed (the estimator's control)")
    ("record-step-divisor", po::value<int>()->default_value(1),
     "K in [1, 64]: the record at the DEM step / K from the bed settled at the case's step (runs with "
     "different K start from one state and differ by the step alone)")
    ("threads", po::value<int>()->default_value(1), "DEM OpenMP threads")
    ("out", po::value<std::string>(), "output HDF5 file")
    ("json", po::bool_switch(), "print the figures of every point as JSON on stdout")
    ("quiet", po::bool_switch(), "no progress");
  auto vm = parse(argc, argv, usage, opts, {});
  if (!vm) return 0;
  if (!vm->count("config")) throw config::ConfigError("--config CASE.json is required");
  if (!vm->count("out")) throw config::ConfigError("--out FILE.h5 is required");
  const sim::SimCase c = sim::load_sim_case(
      (*vm)["config"].as<std::string>(),
      vm->count("set") ? (*vm)["set"].as<std::vector<std::string>>() : std::vector<std::string>{});
  const int threads = (*vm)["threads"].as<int>();
  if (threads < 1) throw config::ConfigError("--threads " + std::to_string(threads) + ": must be >= 1");

  std::vector<double> speeds = c.speeds_rpm;
  if (vm->count("speed-rpm")) speeds = number_list((*vm)["speed-rpm"].as<std::string>(), "--speed-rpm");
  std::vector<std::optional<double>> fills{std::nullopt};
  if (vm->count("fill")) {
    fills.clear();
    for (const auto& f : split_list((*vm)["fill"].as<std::string>(), "--fill")) fills.push_back(parse_fill(f, "--fill"));
  }
  std::vector<sim::bed::Direction> directions;
  for (const auto& d : split_list((*vm)["direction"].as<std::string>(), "--direction")) {
    const auto parsed = sim::bed::parse_direction(d);
    if (!parsed) throw config::ConfigError("--direction " + d + ": expected radial, tangential or axial");
    directions.push_back(*parsed);
  }
  const double nyquist = 0.5 * c.output.sample_rate_hz;
  std::pair<double, double> band{0.02 * nyquist, 0.95 * nyquist};
  if (vm->count("band")) band = band_hz((*vm)["band"].as<std::string>(), "--band");

  std::vector<sim::bed::BedResponseOptions> points;
  for (double rpm : speeds)
    for (const auto& phi : fills)
      for (auto dir : directions) {
        sim::bed::BedResponseOptions o;
        o.speed_rpm = rpm;
        o.filling_rate = phi;
        o.direction = dir;
        o.band_lo_hz = band.first;
        o.band_hi_hz = band.second;
        o.level_m_per_s2 = (*vm)["level-m-s2"].as<double>();
        o.duration_s = vm->count("duration-s") ? (*vm)["duration-s"].as<double>()
                                               : (rpm > 0 ? c.output.duration_at(rpm) : 0.0);
        o.periods = (*vm)["periods"].as<int>();
        o.seed = (*vm)["seed"].as<unsigned long long>();
        o.frozen = (*vm)["frozen"].as<bool>();
        o.record_step_divisor = (*vm)["record-step-divisor"].as<int>();
        o.threads = threads;
        sim::bed::check_bed_response(c, o);
        points.push_back(o);
      }

  std::string command_line = "pdrig";
  for (int i = 0; i < argc; ++i) command_line += std::string(" ") + argv[i];
  const bool quiet = (*vm)["quiet"].as<bool>();
  const bool json = (*vm)["json"].as<bool>();
  std::FILE* info = json ? stderr : stdout;
  std::vector<sim::bed::BedResponsePoint> results;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string label = point_label(points[i]);
    PointProgress progress(!quiet, label);
    results.push_back(sim::bed::run_bed_response(c, points[i], std::ref(progress)));
    progress.done();
    const auto& r = results.back();
    std::fprintf(info,
                 "  %s: %lld particles, bed %.4g kg (load x %.3g), stiffness x %g, DEM dt %.3g s; %zu lines %.4g-%.4g Hz "
                 "(%.3g Hz apart); dissipated %.4g W, walls put in %.4g W (from M(f): %.4g W); energy residual %.3g %% of the dissipated; "
                 "wall %.1f s\n",
                 label.c_str(), r.particles, r.bed_mass_kg, r.load_scale, r.stiffness_scale, r.dt_s, r.frequency_hz.size(),
                 r.frequency_hz.front(), r.frequency_hz.back(), r.frequency_resolution_hz, r.dissipated_power_w, r.wall_power_w,
                 r.spectral_power_w, 100 * r.energy.residual_fraction(), r.wall_time_s);
    const std::string warning =
        energy_balance_warning(label, r.energy.residual_j, r.energy.dissipated_j, r.dt_s, r.rayleigh_time_s);
    if (!warning.empty()) std::fprintf(stderr, "pdrig bed-response: %s\n", warning.c_str());
    std::fflush(info);
  }
  write_bed_response((*vm)["out"].as<std::string>(), c, results, command_line);
  if (json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& r : results) j.push_back(bed_response_json(r));
    std::cout << j.dump(1) << "\n";
  } else {
    std::printf("wrote %s (%zu points)\n", (*vm)["out"].as<std::string>().c_str(), results.size());
  }
  return 0;
}

}  // namespace pdrig::app
