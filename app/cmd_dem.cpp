// pdrig dem CONFIG.json --out RESULT.h5: a DEM-only run (particles, walls, frame motion)
// from the JSON schema of docs/dem-config.md. Writes the time series of damper force,
// moment and energies, per-particle histories and contact forces at the output interval
// to HDF5 (every dataset carries unit, sample_rate_hz, axis, t0_utc_ns), and optionally
// VTK (.vtp) of particles, contact network and walls for ParaView. This file parses the
// options and runs; the HDF5 writer is app/dem_result_writer.cpp.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/dem_result_writer.hpp"
#include "app/progress.hpp"
#include "sim/dem/scenario.hpp"
#include "sim/dem/vtk_writer.hpp"

namespace pdrig::app {

int run_dem(int argc, char** argv) {
  const std::string usage =
      "usage: pdrig dem CONFIG.json --out RESULT.h5 [--vtk DIR] [--quiet]   (threads: OMP_NUM_THREADS)\n\n"
      "Runs the discrete-element model of the particle damper alone (schema:\n"
      "docs/dem-config.md; examples in config/dem/). Prints the time step (from the\n"
      "Rayleigh time), the stiffness scale and progress; writes damper force, moment,\n"
      "energies, particle histories and contact forces at the output interval to HDF5,\n"
      "and VTK PolyData (particles, contacts, walls) every vtk_interval_s to --vtk DIR.";
  po::options_description opts;
  opts.add_options()
    ("config", po::value<std::string>(), "DEM configuration (.json)")
    ("out,o", po::value<std::string>(), "result file (.h5)")
    ("vtk", po::value<std::string>(), "directory for .vtp files (needs vtk_interval_s > 0)")
    ("quiet,q", po::bool_switch(), "no progress output");
  po::positional_options_description pos;
  pos.add("config", 1);
  auto vm = parse(argc, argv, usage, opts, pos);
  if (!vm) return 0;
  if (!vm->count("config")) throw config::ConfigError("CONFIG.json is required");
  if (!vm->count("out")) throw config::ConfigError("--out RESULT.h5 is required");
  const std::filesystem::path cfg = (*vm)["config"].as<std::string>();
  const std::string out = (*vm)["out"].as<std::string>();

  sim::dem::Scenario s = sim::dem::load_scenario(config::Params::load_file(cfg), cfg.parent_path());
  auto& e = *s.engine;
  std::printf("dem: %zu particles, %zu wall triangles, contact model %s\n", e.size(), e.walls().size(),
              s.contact_model.c_str());
  if (s.n_full > 0)
    std::printf("dem: fill %.4f of N_full = %lld -> %zu particles\n", s.filling_rate, s.n_full, e.size());
  std::printf("dem: stiffness scale %g (E multiplied by it); Rayleigh time %.4g s; dt = %.4g s = %.3f T_R\n",
              s.stiffness_scale, s.rayleigh_time_s, e.dt_s(), s.rayleigh_fraction);
  std::filesystem::path vtk_dir;
  long long vtk_every = 0;
  if (vm->count("vtk")) {
    if (!(s.vtk_interval_s > 0)) throw config::ConfigError("--vtk needs vtk_interval_s > 0 in " + cfg.string());
    vtk_dir = (*vm)["vtk"].as<std::string>();
    std::filesystem::create_directories(vtk_dir);
    vtk_every = std::max(1LL, std::llround(s.vtk_interval_s / s.output_interval_s));
  }
  Progress progress(!(*vm)["quiet"].as<bool>());
  const auto t0 = std::chrono::steady_clock::now();
  const long long n_out = std::llround(s.duration_s / s.output_interval_s);
  sim::dem::DemResult r = sim::dem::run_scenario(s, [&](std::size_t k, sim::dem::Engine& eng) {
    if (vtk_every > 0 && static_cast<long long>(k) % vtk_every == 0) {
      char name[64];
      std::snprintf(name, sizeof name, "%06zu", k);
      sim::dem::write_particles_vtp(eng, vtk_dir / (std::string("particles_") + name + ".vtp"));
      sim::dem::write_contacts_vtp(eng, vtk_dir / (std::string("contacts_") + name + ".vtp"));
      sim::dem::write_walls_vtp(eng, vtk_dir / (std::string("walls_") + name + ".vtp"));
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char line[200];
    std::snprintf(line, sizeof line, "dem: t = %.4g s (%zu/%lld outputs), %lld contacts, %.1f s wall", eng.time_s(), k,
                  n_out, eng.stats().pair_contacts + eng.stats().wall_contacts, wall);
    progress.update(line);
  });
  progress.done();
  write_dem_result(out, s, r, cfg.string());
  const auto& last = r.samples.back();
  std::printf("dem: %.4g s simulated in %.1f s; dissipated %.4g J (normal %.3g, friction %.3g, rolling %.3g); "
              "energy balance residual %.3g J\n",
              last.time_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              last.energies.dissipated_total_j(), last.energies.dissipated_normal_j, last.energies.dissipated_friction_j,
              last.energies.dissipated_rolling_j, last.balance_residual_j);
  std::printf("wrote %s (stiffness scale %g)\n", out.c_str(), s.stiffness_scale);
  return 0;
}

}  // namespace pdrig::app
