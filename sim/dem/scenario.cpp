#include "sim/dem/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "sim/dem/contact/contact_law.hpp"

namespace pdrig::sim::dem {

namespace {

Vec3 vec3(const config::Params& p, const std::string& key) {
  const std::vector<double> v = p.numbers(key);
  if (v.size() != 3) p.fail(key, "expected an array of 3 numbers");
  return Vec3(v[0], v[1], v[2]);
}

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& f) {
  std::filesystem::path p(f);
  return p.is_absolute() ? p : base / p;
}

}  // namespace

std::vector<Vec3> fill_cylinder(double rc, double len, const Vec3& c0, double r, long long count,
                                unsigned long long seed, bool periodic_z) {
  const double gap = 0.02 * r;
  const double a = 2.0 * std::sqrt(2.0) * (r + 0.5 * gap);  // FCC cube edge: neighbours 2r + gap apart
  const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
  std::vector<Vec3> sites;
  const int nxy = static_cast<int>(std::ceil(rc / a)) + 1, nz = static_cast<int>(std::ceil(len / a)) + 1;
  // Periodic along z: an even number of (001) layers stretched to tile the period exactly,
  // so the lattice continues across the boundary without overlaps and without end margins.
  const int layers = periodic_z ? 2 * static_cast<int>(std::floor(len / a)) : 0;
  if (periodic_z && layers < 2)
    throw config::ConfigError("fill: periodic length " + std::to_string(len) + " m is shorter than two lattice layers");
  const double stretch = periodic_z ? len / (layers * 0.5 * a) : 1.0;
  for (int k = 0; k <= nz; ++k)
    for (int j = -nxy; j <= nxy; ++j)
      for (int i = -nxy; i <= nxy; ++i)
        for (const Vec3& b : basis) {
          Vec3 q = a * (Vec3(i, j, k) + b);
          if (std::hypot(q.x(), q.y()) > rc - r - gap) continue;
          if (periodic_z) {
            q.z() = (q.z() + 0.25 * a) * stretch;  // layer centres at (m + 1/2) len / layers
            if (q.z() < len) sites.push_back(c0 + q);
          } else if (q.z() >= r + gap && q.z() <= len - r - gap) {
            sites.push_back(c0 + q);
          }
        }
  if (count > static_cast<long long>(sites.size()))
    throw config::ConfigError("fill: " + std::to_string(count) + " particles do not fit the cavity (" +
                              std::to_string(sites.size()) + " lattice sites)");
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i) {
    std::uniform_int_distribution<std::size_t> pick(i, sites.size() - 1);
    std::swap(sites[i], sites[pick(rng)]);
  }
  sites.resize(count);
  return sites;
}

double packing_fraction_in_cylinder(const std::vector<Vec3>& centres, double r, const Vec3& c, double rho,
                                    double z0, double z1, int n) {
  long long inside = 0, total = 0;
  const double r2 = r * r;
  std::vector<Vec3> near;
  for (const Vec3& p : centres)
    if (p.z() > z0 - r && p.z() < z1 + r && std::hypot(p.x() - c.x(), p.y() - c.y()) < rho + r) near.push_back(p);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 q(c.x() + rho * (2.0 * (i + 0.5) / n - 1.0), c.y() + rho * (2.0 * (j + 0.5) / n - 1.0),
                     z0 + (z1 - z0) * (k + 0.5) / n);
        if (std::hypot(q.x() - c.x(), q.y() - c.y()) > rho) continue;
        ++total;
        for (const Vec3& p : near)
          if ((p - q).squaredNorm() < r2) { ++inside; break; }
      }
  return total ? static_cast<double>(inside) / total : 0.0;
}

PourResult pour_cylinder(MaterialTable mats, int pmat, int wmat, double rc, double len, double r,
                         unsigned long long seed, double settle_time_s) {
  mats.set_stiffness_scale(1e-3);
  EngineOptions opt;
  opt.gravity_m_per_s2 = Vec3(0, 0, -9.81);
  opt.skin_m = 0.2 * r;
  const Material& m = mats.material(pmat);
  opt.dt_s = 0.2 * rayleigh_time_s(r, mats.scaled_youngs_modulus_pa(pmat), m.poisson_ratio, m.density_kg_per_m3);
  Engine e(mats, make_contact_law("hertz_mindlin", config::Params::from_json(nlohmann::json::object(), "pour")), opt);
  e.set_walls(make_capped_cylinder(rc, 3.0 * len, Vec3::Zero(), 48, 12), wmat);
  // 1.2 x the spheres of a 0.64 packing: more than the brim holds.
  const long long n = std::llround(1.2 * 0.64 * rc * rc * len / (4.0 / 3.0 * r * r * r));
  for (const Vec3& x : fill_cylinder(rc, 3.0 * len, Vec3::Zero(), r, n, seed)) e.add_particle({x, Vec3::Zero(), Vec3::Zero(), r, pmat});
  e.step(std::llround(settle_time_s / opt.dt_s));
  PourResult out;
  double top = 0;
  for (std::size_t i = 0; i < e.size(); ++i) {
    out.positions_m.push_back(e.position(i));
    top = std::max(top, e.position(i).z());
    if (e.position(i).z() < len) ++out.n_full;
  }
  out.core_packing_fraction =
      packing_fraction_in_cylinder(out.positions_m, r, Vec3::Zero(), rc - 3 * r, 3 * r, std::min(len, top - 3 * r));
  return out;
}

std::vector<ParticleState> read_liggghts_dump(const std::filesystem::path& file, int material) {
  std::ifstream in(file);
  if (!in) throw config::ConfigError(file.string() + ": cannot open particle file");
  std::string line;
  std::vector<ParticleState> out;
  bool atoms = false;
  std::size_t ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (line.rfind("ITEM: ATOMS", 0) == 0) { atoms = true; continue; }
    if (!atoms || line.empty()) continue;
    std::istringstream s(line);
    long id, type;
    ParticleState p;
    if (!(s >> id >> type >> p.position_m.x() >> p.position_m.y() >> p.position_m.z() >> p.radius_m >>
          p.velocity_m_per_s.x() >> p.velocity_m_per_s.y() >> p.velocity_m_per_s.z()))
      throw config::ConfigError(file.string() + ":" + std::to_string(ln) + ": expected 'id type x y z radius vx vy vz'");
    p.material = material;
    out.push_back(p);
  }
  if (out.empty()) throw config::ConfigError(file.string() + ": no 'ITEM: ATOMS' section with particles");
  return out;
}

namespace {

MaterialTable read_materials(const config::Params& p) {
  MaterialTable mats;
  for (const config::Params& m : p.children("materials")) {
    Material mm{m.text("name"), m.positive("youngs_modulus_pa"), m.number_in("poisson_ratio", -1, 0.5, true, true),
                m.positive("density_kg_per_m3")};
    mats.add(mm, m.where("").substr(0, m.where("").size() - 1));
    m.finish();
  }
  for (const config::Params& in : p.children("interactions")) {
    const std::vector<std::string> names = in.texts("materials");
    if (names.size() != 2) in.fail("materials", "expected two material names");
    PairCoefficients c{in.number_in("restitution", 0, 1, true, false), in.number_in("sliding_friction", 0, 10),
                       in.number_in("rolling_friction", 0, 10)};
    mats.set_pair(mats.index(names[0]), mats.index(names[1]), c, in.where("").substr(0, in.where("").size() - 1));
    in.finish();
  }
  return mats;
}

// The model by name from the registry; it reads its own parameters (all but "model").
std::unique_ptr<ContactLaw> read_contact_law(const config::Params& p, std::string& model) {
  const config::Params contact = p.child("contact");
  model = contact.text("model");
  const config::Params model_params = contact.optional_child("parameters").value_or(
      config::Params::from_json(nlohmann::json::object(), contact.where("parameters")));
  contact.finish();
  return make_contact_law(model, model_params);
}

// All options but the time step (which needs the particles).
EngineOptions read_options(const config::Params& p) {
  EngineOptions opt;
  opt.gravity_m_per_s2 = vec3(p, "gravity_m_per_s2");
  opt.skin_m = p.number_in("skin_m", 0, 1, false);
  opt.resort_interval = static_cast<int>(p.integer_in("resort_interval", 0, 1000000));
  if (p.has("periodic_z_m")) {
    const std::vector<double> z = p.numbers("periodic_z_m");
    if (z.size() != 2 || !(z[1] > z[0])) p.fail("periodic_z_m", "expected [z_lo, z_hi] with z_hi > z_lo");
    opt.periodic_z = true;
    opt.z_lo_m = z[0];
    opt.z_hi_m = z[1];
  }
  return opt;
}

// Particles given by a LIGGGHTS dump ("file") or one by one ("list").
std::vector<ParticleState> read_given_particles(const config::Params& pp, const std::string& source, int pmat,
                                                const std::filesystem::path& base) {
  std::vector<ParticleState> parts;
  if (source == "file") {
    parts = read_liggghts_dump(resolve(base, pp.text("file")), pmat);
  } else if (source == "list") {
    const double r = pp.positive("radius_m");
    for (const config::Params& q : pp.children("list")) {
      ParticleState st;
      st.position_m = vec3(q, "position_m");
      st.velocity_m_per_s = q.has("velocity_m_per_s") ? vec3(q, "velocity_m_per_s") : Vec3::Zero();
      st.radius_m = r;
      st.material = pmat;
      q.finish();
      parts.push_back(st);
    }
  }
  return parts;
}

struct Walls {
  WallMesh mesh;
  std::string kind;
  double radius_m = 0, length_m = 0;  // capped_cylinder
  Vec3 base_centre_m = Vec3::Zero();
};

Walls read_walls(const config::Params& w, const std::filesystem::path& base) {
  Walls out;
  out.kind = w.choice("kind", {"stl", "capped_cylinder"});
  if (out.kind == "stl") {
    out.mesh = load_stl(resolve(base, w.text("file")));
  } else {
    out.radius_m = w.positive("radius_m");
    out.length_m = w.positive("length_m");
    out.base_centre_m = vec3(w, "base_centre_m");
    out.mesh = make_capped_cylinder(out.radius_m, out.length_m, out.base_centre_m,
                                    static_cast<int>(w.integer_in("segments", 3, 100000)),
                                    static_cast<int>(w.integer_in("axial_divisions", 1, 100000)), w.flag_or("caps", true));
  }
  return out;
}

// A "fill": the cavity filled to `filling_rate` of its full count (given, poured or from a
// packing fraction) on a jittered lattice.
void fill_particles(const config::Params& pp, const config::Params& w, const Walls& walls, const MaterialTable& mats,
                    int pmat, bool periodic_z, Scenario& s, std::vector<ParticleState>& parts) {
  if (walls.kind != "capped_cylinder") pp.fail("source", "a fill needs walls.kind = capped_cylinder");
  const double r = pp.positive("radius_m");
  s.filling_rate = pp.number_in("filling_rate", 0, 1, true, false);
  if (pp.has("n_full")) {
    s.n_full = pp.integer_in("n_full", 1, 100000000);
  } else if (auto pour = pp.optional_child("pour")) {
    // Base of the cavity at the origin for the pour; only the count matters.
    const PourResult pr = pour_cylinder(mats, pmat, mats.index(w.text("material")), walls.radius_m, walls.length_m, r,
                                        static_cast<unsigned long long>(pour->integer_in("seed", 0, 1LL << 62)),
                                        pour->positive("settle_time_s"));
    pour->finish();
    s.n_full = pr.n_full;
  } else {
    const double pf = pp.number_in("packing_fraction", 0.3, 0.74);
    s.n_full = std::llround(pf * walls.radius_m * walls.radius_m * walls.length_m / (4.0 / 3.0 * r * r * r));
  }
  const long long n = std::llround(s.filling_rate * s.n_full);
  for (const Vec3& x : fill_cylinder(walls.radius_m, walls.length_m, walls.base_centre_m, r, n,
                                     static_cast<unsigned long long>(pp.integer_in("seed", 0, 1LL << 62)), periodic_z))
    parts.push_back({x, Vec3::Zero(), Vec3::Zero(), r, pmat});
}

FrameMotion read_frame(const config::Params& p) {
  FrameMotion fm;
  if (auto f = p.optional_child("frame")) {
    fm.kind = f->choice("kind", {"inertial", "co_rotating"}) == "inertial" ? FrameKind::inertial : FrameKind::co_rotating;
    fm.speed_rad_per_s = f->number("speed_rpm") * 2.0 * std::numbers::pi / 60.0;
    fm.axis_origin_m = vec3(*f, "axis_origin_m");
    f->finish();
  }
  if (auto v = p.optional_child("vibration")) {
    fm.vibration_amplitude_m = v->number_in("amplitude_m", 0, 1);
    fm.vibration_frequency_hz = v->number_in("frequency_hz", 0, 1e7);
    fm.vibration_direction = vec3(*v, "direction");
    if (!(fm.vibration_direction.norm() > 0)) v->fail("direction", "must not be the zero vector");
    v->finish();
  }
  return fm;
}

// The time step, given or as a fraction of the smallest Rayleigh time of the particles.
void read_time_step(const config::Params& p, const std::vector<ParticleState>& parts, const MaterialTable& mats,
                    EngineOptions& opt, Scenario& s) {
  double tr = INFINITY;
  for (const auto& q : parts)
    tr = std::min(tr, rayleigh_time_s(q.radius_m, mats.scaled_youngs_modulus_pa(q.material),
                                      mats.material(q.material).poisson_ratio, mats.material(q.material).density_kg_per_m3));
  if (parts.empty()) p.fail("particles", "no particles");
  s.rayleigh_time_s = tr;
  const config::Params ts = p.child("time_step");
  if (ts.has("dt_s")) {
    opt.dt_s = ts.positive("dt_s");
  } else {
    opt.dt_s = ts.number_in("rayleigh_fraction", 0, 1, true) * tr;
  }
  ts.finish();
  s.rayleigh_fraction = opt.dt_s / tr;
}

void add_particles(Engine& e, std::vector<ParticleState> parts, const std::string& init, const FrameMotion& fm) {
  const Vec3 wz(0, 0, fm.speed_rad_per_s);
  for (auto& q : parts) {
    if (init == "rest") q.velocity_m_per_s.setZero();
    if (init == "rigid_rotation" && fm.kind == FrameKind::inertial) {
      q.velocity_m_per_s = wz.cross(q.position_m - fm.axis_origin_m);
    } else if (init == "rigid_rotation") {
      q.velocity_m_per_s.setZero();  // at rest in the co-rotating frame
    }
    e.add_particle(q);
  }
}

}  // namespace

Scenario load_scenario(const config::Params& p, const std::filesystem::path& base) {
  Scenario s;
  MaterialTable mats = read_materials(p);
  s.stiffness_scale = p.number_in("stiffness_scale", 0, 1e6, true);
  mats.set_stiffness_scale(s.stiffness_scale);
  auto law = read_contact_law(p, s.contact_model);
  EngineOptions opt = read_options(p);

  // Particles (needed before the time step: the Rayleigh time depends on them).
  const config::Params pp = p.child("particles");
  const int pmat = mats.index(pp.text("material"));
  const std::string source = pp.choice("source", {"file", "list", "fill"});
  std::vector<ParticleState> parts = read_given_particles(pp, source, pmat, base);
  const config::Params w = p.child("walls");
  Walls walls = read_walls(w, base);
  const int wmat = mats.index(w.text("material"));
  if (source == "fill") fill_particles(pp, w, walls, mats, pmat, opt.periodic_z, s, parts);
  pp.finish();
  w.finish();

  const FrameMotion fm = read_frame(p);
  const std::string init = p.choice_or("initial_velocity", {"as_given", "rest", "rigid_rotation"}, "as_given");
  read_time_step(p, parts, mats, opt, s);
  s.duration_s = p.number_in("duration_s", 0, 1e6, true);
  s.output_interval_s = p.number_in("output_interval_s", 0, 1e6, true);
  s.vtk_interval_s = p.number_in("vtk_interval_s", 0, 1e6);
  p.finish();

  s.engine = std::make_unique<Engine>(std::move(mats), std::move(law), opt);
  s.engine->keep_pair_forces(true);  // the frames list every contact with its force
  s.engine->set_walls(std::move(walls.mesh), wmat);
  s.engine->set_frame(fm);
  add_particles(*s.engine, std::move(parts), init, fm);
  return s;
}

DemResult run_scenario(Scenario& s, const std::function<void(std::size_t, Engine&)>& on_output) {
  Engine& e = *s.engine;
  e.prepare();  // the first record reports the forces and energies of the initial state
  DemResult r;
  r.radius_m.resize(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) r.radius_m[e.id(i)] = e.radius(i);
  r.element_ids = e.walls().element_ids;
  const long long steps_per_output = std::max(1LL, std::llround(s.output_interval_s / e.dt_s()));
  const long long total = std::llround(s.duration_s / e.dt_s());
  auto record = [&]() {
    DemSample smp;
    smp.energies = e.energies();
    smp.balance_residual_j = e.energy_balance_residual_j();
    smp.time_s = e.time_s();
    smp.damper_force_n = e.wall_loads().total_force_n;
    smp.damper_moment_nm = e.wall_loads().total_moment_nm;
    smp.pair_contacts = e.stats().pair_contacts;
    smp.wall_contacts = e.stats().wall_contacts;
    r.samples.push_back(smp);
    DemFrame f;
    f.time_s = e.time_s();
    std::vector<std::size_t> order(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) order[e.id(i)] = i;
    for (std::size_t k = 0; k < e.size(); ++k) {
      const std::size_t i = order[k];
      f.ids.push_back(e.id(i));
      f.position_m.push_back(e.position(i));
      f.velocity_m_per_s.push_back(e.velocity(i));
      f.omega_rad_per_s.push_back(e.omega(i));
    }
    f.pair_contacts = e.pair_contacts();
    f.wall_contacts = e.wall_contacts();
    r.frames.push_back(std::move(f));
    if (on_output) on_output(r.frames.size() - 1, e);
  };
  record();
  for (long long done = 0; done < total;) {
    const long long n = std::min(steps_per_output, total - done);
    e.step(n);
    done += n;
    record();
  }
  return r;
}

}  // namespace pdrig::sim::dem
