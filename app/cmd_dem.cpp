// pdrig dem CONFIG.json --out RESULT.h5: a DEM-only run (particles, walls, frame motion)
// from the JSON schema of docs/dem-config.md. Writes the time series of damper force,
// moment and energies, per-particle histories and contact forces at the output interval
// to HDF5 (every dataset carries unit, sample_rate_hz, axis, t0_utc_ns), and optionally
// VTK (.vtp) of particles, contact network and walls for ParaView.
#include <hdf5.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/progress.hpp"
#include "sim/dem/scenario.hpp"
#include "sim/dem/vtk_writer.hpp"

namespace pdrig::app {

namespace {

using sim::dem::Vec3;

class H5File {
 public:
  explicit H5File(const std::string& path) {
    id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (id_ < 0) throw std::runtime_error(path + ": cannot create HDF5 file");
  }
  ~H5File() { if (id_ >= 0) H5Fclose(id_); }
  hid_t id() const { return id_; }

 private:
  hid_t id_ = -1;
};

void attr_text(hid_t obj, const char* name, const std::string& v) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, v.size() + 1);
  hid_t s = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, t, v.c_str());
  H5Aclose(a); H5Sclose(s); H5Tclose(t);
}
void attr_num(hid_t obj, const char* name, double v) {
  hid_t s = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, s, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
  H5Aclose(a); H5Sclose(s);
}
void attr_int(hid_t obj, const char* name, long long v) {
  hid_t s = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name, H5T_NATIVE_LLONG, s, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_LLONG, &v);
  H5Aclose(a); H5Sclose(s);
}

struct Meta {
  double rate_hz;
};

template <class T>
void dataset(hid_t loc, const std::string& name, const std::vector<T>& data, std::vector<hsize_t> dims,
             const std::string& unit, const std::string& axis, const Meta& m) {
  hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_LLONG;
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total != data.size()) throw std::logic_error("hdf5 dataset " + name + ": size mismatch");
  hid_t s = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  hid_t d = H5Dcreate2(loc, name.c_str(), type, s, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  if (d < 0) throw std::runtime_error("cannot create dataset " + name);
  if (total) H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  attr_text(d, "unit", unit);
  attr_num(d, "sample_rate_hz", m.rate_hz);
  attr_text(d, "axis", axis);
  attr_int(d, "t0_utc_ns", 0);
  H5Dclose(d); H5Pclose(lcpl); H5Sclose(s);
}

void write_result(const std::string& path, const sim::dem::Scenario& s, const sim::dem::DemResult& r,
                  const std::string& config_file) {
  H5File f(path);
  const hid_t root = f.id();
  const auto& e = *s.engine;
  attr_text(root, "pdrig_kind", "dem_result");
  attr_text(root, "config_file", config_file);
  attr_text(root, "contact_model", s.contact_model);
  attr_num(root, "stiffness_scale", s.stiffness_scale);
  attr_num(root, "dt_s", e.dt_s());
  attr_num(root, "rayleigh_time_s", s.rayleigh_time_s);
  attr_num(root, "rayleigh_fraction", s.rayleigh_fraction);
  attr_text(root, "frame", e.frame().kind == sim::dem::FrameKind::inertial ? "inertial" : "co_rotating");
  attr_int(root, "particles", static_cast<long long>(e.size()));
  if (s.n_full > 0) {
    attr_int(root, "n_full", s.n_full);
    attr_num(root, "filling_rate", s.filling_rate);
  }
  const Meta m{1.0 / s.output_interval_s};
  const hsize_t nt = r.samples.size();
  std::vector<double> t, f3, m3;
  for (const auto& x : r.samples) {
    t.push_back(x.time_s);
    for (int k = 0; k < 3; ++k) { f3.push_back(x.damper_force_n[k]); m3.push_back(x.damper_moment_nm[k]); }
  }
  dataset(root, "time_s", t, {nt}, "s", "", m);
  dataset(root, "damper/force_n", f3, {nt, 3}, "N", "x,y,z", m);
  dataset(root, "damper/moment_nm", m3, {nt, 3}, "N m", "x,y,z", m);
  auto series = [&](const char* name, auto get) {
    std::vector<double> v;
    for (const auto& x : r.samples) v.push_back(get(x));
    dataset(root, std::string("energy/") + name, v, {nt}, "J", "", m);
  };
  series("kinetic_translational_j", [](const auto& x) { return x.energies.kinetic_translational_j; });
  series("kinetic_rotational_j", [](const auto& x) { return x.energies.kinetic_rotational_j; });
  series("elastic_j", [](const auto& x) { return x.energies.elastic_j; });
  series("dissipated_normal_j", [](const auto& x) { return x.energies.dissipated_normal_j; });
  series("dissipated_friction_j", [](const auto& x) { return x.energies.dissipated_friction_j; });
  series("dissipated_rolling_j", [](const auto& x) { return x.energies.dissipated_rolling_j; });
  series("wall_work_j", [](const auto& x) { return x.energies.wall_work_j; });
  series("body_work_j", [](const auto& x) { return x.energies.body_work_j; });
  series("balance_residual_j", [](const auto& x) { return x.balance_residual_j; });
  std::vector<long long> pc, wc;
  for (const auto& x : r.samples) { pc.push_back(x.pair_contacts); wc.push_back(x.wall_contacts); }
  dataset(root, "contacts/pair_count", pc, {nt}, "1", "", m);
  dataset(root, "contacts/wall_count", wc, {nt}, "1", "", m);

  const hsize_t np = e.size();
  std::vector<double> pos, vel, om;
  for (const auto& fr : r.frames)
    for (hsize_t i = 0; i < np; ++i)
      for (int k = 0; k < 3; ++k) {
        pos.push_back(fr.position_m[i][k]);
        vel.push_back(fr.velocity_m_per_s[i][k]);
        om.push_back(fr.omega_rad_per_s[i][k]);
      }
  dataset(root, "particles/position_m", pos, {nt, np, 3}, "m", "time,particle,xyz", m);
  dataset(root, "particles/velocity_m_per_s", vel, {nt, np, 3}, "m/s", "time,particle,xyz", m);
  dataset(root, "particles/omega_rad_per_s", om, {nt, np, 3}, "rad/s", "time,particle,xyz", m);
  dataset(root, "particles/radius_m", r.radius_m, {np}, "m", "particle", m);
  // Contact force history, flattened: rows of output k are offset[k] .. offset[k+1]-1.
  std::vector<long long> po{0}, wo{0}, pids, wids;
  std::vector<double> pf, pp, wf, wp;
  for (const auto& fr : r.frames) {
    for (const auto& c : fr.pair_contacts) {
      pids.push_back(c.id_i); pids.push_back(c.id_j);
      for (int k = 0; k < 3; ++k) { pf.push_back(c.force_on_i_n[k]); pp.push_back(c.point_m[k]); }
    }
    po.push_back(static_cast<long long>(pids.size() / 2));
    for (const auto& c : fr.wall_contacts) {
      wids.push_back(c.id); wids.push_back(r.element_ids[c.triangle]);
      for (int k = 0; k < 3; ++k) { wf.push_back(c.force_on_wall_n[k]); wp.push_back(c.point_m[k]); }
    }
    wo.push_back(static_cast<long long>(wids.size() / 2));
  }
  const hsize_t npc = pids.size() / 2, nwc = wids.size() / 2;
  dataset(root, "contacts/pair_offset", po, {nt + 1}, "1", "time", m);
  dataset(root, "contacts/pair_ids", pids, {npc, 2}, "1", "contact,(i,j)", m);
  dataset(root, "contacts/pair_force_on_i_n", pf, {npc, 3}, "N", "contact,xyz", m);
  dataset(root, "contacts/pair_point_m", pp, {npc, 3}, "m", "contact,xyz", m);
  dataset(root, "contacts/wall_offset", wo, {nt + 1}, "1", "time", m);
  dataset(root, "contacts/wall_ids", wids, {nwc, 2}, "1", "contact,(particle,element)", m);
  dataset(root, "contacts/wall_force_on_wall_n", wf, {nwc, 3}, "N", "contact,xyz", m);
  dataset(root, "contacts/wall_point_m", wp, {nwc, 3}, "m", "contact,xyz", m);
}

}  // namespace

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
  write_result(out, s, r, cfg.string());
  const auto& last = r.samples.back();
  std::printf("dem: %.4g s simulated in %.1f s; dissipated %.4g J (normal %.3g, friction %.3g, rolling %.3g); "
              "energy balance residual %.3g J\n",
              last.time_s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
              last.energies.dissipated_total_j(), last.energies.dissipated_normal_j, last.energies.dissipated_friction_j,
              last.energies.dissipated_rolling_j, last.balance_residual_j);
  std::printf("wrote %s (stiffness scale %g)\n", out.c_str(), s.stiffness_scale);
  return 0;
}

const Registration register_dem{{"dem", "run the discrete-element damper model alone (JSON config -> HDF5, VTK)", &run_dem}};

}  // namespace pdrig::app
