// DEM engine: set-up, the frame and mesh pose, the step driver and the results; model
// and layout in engine.hpp, the contact laws in contact/*.cpp.
#include "sim/dem/engine.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "config/value_text.hpp"

namespace pdrig::sim::dem {

using config::value_text;

Engine::Engine(MaterialTable materials, std::unique_ptr<ContactLaw> law, EngineOptions options)
    : materials_(std::move(materials)), law_(std::move(law)), opt_(options),
      z_(options.periodic_z, options.z_lo_m, options.z_hi_m) {
  if (!law_) throw std::invalid_argument("dem engine: no contact law");
  for (int a = 0; a < materials_.size(); ++a)
    for (int b = 0; b < materials_.size(); ++b)
      if (materials_.has_pair(a, b) && materials_.pair(a, b).rolling_friction > 0) rolling_ = true;
  if (!(opt_.dt_s > 0)) throw std::invalid_argument("dem engine: dt_s = " + value_text(opt_.dt_s) + " s: must be > 0");
  if (!(opt_.skin_m >= 0))
    throw std::invalid_argument("dem engine: skin_m = " + value_text(opt_.skin_m) + " m: must be >= 0");
  if (opt_.periodic_z && !(opt_.z_hi_m > opt_.z_lo_m))
    throw std::invalid_argument("dem engine: periodic_z needs z_hi_m > z_lo_m (z_lo_m = " + value_text(opt_.z_lo_m) +
                                " m, z_hi_m = " + value_text(opt_.z_hi_m) + " m)");
}

Engine::~Engine() = default;

int Engine::add_particle(const ParticleState& p) {
  const std::string where = "dem particle " + std::to_string(id_.size());
  if (!(p.radius_m > 0)) throw std::invalid_argument(where + ": radius_m = " + value_text(p.radius_m) + " m: must be > 0");
  if (p.material < 0 || p.material >= materials_.size())
    throw std::invalid_argument(where + ": material = " + std::to_string(p.material) + ": must be in [0, " +
                                std::to_string(materials_.size()) + ")");
  const Material& m = materials_.material(p.material);
  const double mass = m.density_kg_per_m3 * 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius_m, 3);
  pos_.push_back(p.position_m);
  vel_.push_back(p.velocity_m_per_s);
  omega_.push_back(p.omega_rad_per_s);
  force_.push_back(Vec3::Zero());
  torque_.push_back(Vec3::Zero());
  rolling_torque_.push_back(Vec3::Zero());
  body_build_.push_back(p.position_m);
  radius_.push_back(p.radius_m);
  mass_.push_back(mass);
  inv_mass_.push_back(1.0 / mass);
  inv_inertia_.push_back(1.0 / (0.4 * mass * p.radius_m * p.radius_m));
  material_.push_back(p.material);
  const int id = static_cast<int>(id_.size());
  id_.push_back(id);
  wall_slots_.emplace_back();
  wall_count_.push_back(0);
  if (p.radius_m > max_radius_) {
    max_radius_ = p.radius_m;
    tri_grid_.clear();  // its triangles were grown by the old largest reach: rebuild at the next list build
  }
  lists_valid_ = forces_valid_ = false;
  energy_.clear_reference();
  return id;
}

std::size_t Engine::index_of(int id) const {
  for (std::size_t i = 0; i < id_.size(); ++i)
    if (id_[i] == id) return i;
  throw std::out_of_range("dem engine: no particle with id " + std::to_string(id) + " (ids 0 to " +
                          std::to_string(static_cast<long long>(id_.size()) - 1) + ")");
}

void Engine::set_walls(WallMesh mesh, int material) {
  mesh.validate("dem walls");
  if (material < 0 || material >= materials_.size())
    throw std::invalid_argument("dem walls: material = " + std::to_string(material) + ": must be in [0, " +
                                std::to_string(materials_.size()) + ")");
  mesh_ = std::move(mesh);
  wall_material_ = material;
  tri_centroid_.clear();
  for (const auto& t : mesh_.triangles)
    tri_centroid_.push_back((mesh_.vertices_m[t[0]] + mesh_.vertices_m[t[1]] + mesh_.vertices_m[t[2]]) / 3.0);
  tri_normal_.clear();
  tri_offset_m_.clear();
  for (const auto& t : mesh_.triangles) {
    const Vec3& a = mesh_.vertices_m[t[0]];
    const Vec3 nrm = (mesh_.vertices_m[t[1]] - a).cross(mesh_.vertices_m[t[2]] - a).normalized();
    tri_normal_.push_back(nrm);
    tri_offset_m_.push_back(nrm.dot(a));
  }
  wall_book_.set_mesh(mesh_.size());
  tri_grid_.clear();
  rest_vertices_m_.clear();
  wall_u0_m_.clear();
  wall_v_.clear();
  lists_valid_ = forces_valid_ = false;
}

void Engine::set_frame(const FrameMotion& motion) {
  update_frame(motion);
  lists_valid_ = forces_valid_ = false;
}

void Engine::update_frame(const FrameMotion& motion) {
  frame_ = motion;
  if (frame_.vibration_direction.norm() > 0) frame_.vibration_direction.normalize();
  update_mesh_transform();
}

double Engine::rayleigh_time_s() const {
  double t = INFINITY;
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    const Material& m = materials_.material(material_[i]);
    t = std::min(t, dem::rayleigh_time_s(radius_[i], materials_.scaled_youngs_modulus_pa(material_[i]),
                                         m.poisson_ratio, m.density_kg_per_m3));
  }
  return t;
}

void Engine::set_wall_deformation(std::vector<Vec3> u, std::vector<Vec3> v) {
  const std::size_t nv = mesh_.vertices_m.size();
  if (u.size() != nv || v.size() != nv)
    throw std::invalid_argument("dem walls: deformation of " + std::to_string(u.size()) + " / " +
                                std::to_string(v.size()) + " vertices for a mesh of " + std::to_string(nv));
  double peak = 0;
  for (const Vec3& x : u) peak = std::max(peak, x.norm());
  if (!(peak <= 0.25 * opt_.skin_m))
    throw std::invalid_argument("dem walls: elastic displacement " + std::to_string(peak) +
                                " m exceeds a quarter of the skin (" + std::to_string(opt_.skin_m) + " m)");
  if (rest_vertices_m_.empty()) rest_vertices_m_ = mesh_.vertices_m;
  wall_u0_m_ = std::move(u);
  wall_v_ = std::move(v);
  wall_t0_s_ = time_s_;
  deform_walls();
}

void Engine::deform_walls() {
  const double dt = time_s_ - wall_t0_s_;
  for (std::size_t k = 0; k < mesh_.vertices_m.size(); ++k)
    mesh_.vertices_m[k] = rest_vertices_m_[k] + wall_u0_m_[k] + dt * wall_v_[k];
  for (std::size_t t = 0; t < mesh_.triangles.size(); ++t) {
    const auto& tv = mesh_.triangles[t];
    const Vec3& a = mesh_.vertices_m[tv[0]];
    tri_centroid_[t] = (a + mesh_.vertices_m[tv[1]] + mesh_.vertices_m[tv[2]]) / 3.0;
    tri_normal_[t] = (mesh_.vertices_m[tv[1]] - a).cross(mesh_.vertices_m[tv[2]] - a).normalized();
    tri_offset_m_[t] = tri_normal_[t].dot(a);
  }
}

void Engine::update_mesh_transform() {
  if (!wall_v_.empty()) deform_walls();
  const double w = frame_.speed_rad_per_s;
  const double wv = 2.0 * std::numbers::pi * frame_.vibration_frequency_hz;
  if (frame_.kind == FrameKind::inertial) {
    mesh_omega_ = w;
    mesh_u_dot_ = frame_.vibration_amplitude_m * wv * std::cos(wv * time_s_) * frame_.vibration_direction;
    frame_body_accel_ = opt_.gravity_m_per_s2;
  } else {
    mesh_omega_ = 0;
    mesh_u_dot_ = Vec3::Zero();
    const Vec3 u = frame_.vibration_amplitude_m * std::sin(wv * time_s_) * frame_.vibration_direction;
    const double th = frame_.prescribed ? frame_.angle_rad + w * (time_s_ - frame_.since_s) : w * time_s_;
    const Vec3 origin_accel = frame_.prescribed ? frame_.origin_acceleration_m_per_s2 : Vec3(-wv * wv * u);
    // Inertial vectors seen in the frame: R(-theta) v.
    frame_body_accel_ = rot_z(std::cos(th), -std::sin(th), opt_.gravity_m_per_s2 - origin_accel);
  }
  pose_ = mesh_pose_at(time_s_);  // the same arithmetic as the rebuild test's pose
}

Engine::MeshPose Engine::mesh_pose_at(double t) const {
  MeshPose p;
  if (frame_.kind != FrameKind::inertial) return p;  // the mesh is still in its own frame
  const double wv = 2.0 * std::numbers::pi * frame_.vibration_frequency_hz;
  const double angle = frame_.speed_rad_per_s * t;
  p.cos = std::cos(angle);
  p.sin = std::sin(angle);
  p.u = frame_.vibration_amplitude_m * std::sin(wv * t) * frame_.vibration_direction;
  return p;
}

std::vector<Vec3> Engine::wall_vertices_now() const {
  std::vector<Vec3> v;
  v.reserve(mesh_.vertices_m.size());
  for (const Vec3& x : mesh_.vertices_m) v.push_back(from_body(x));
  return v;
}

void Engine::check_material_pairs() const {
  // Every material pair that can meet needs coefficients (throws naming the pair).
  std::vector<char> present(materials_.size(), 0);
  for (int m : material_) present[m] = 1;
  for (int a = 0; a < materials_.size(); ++a) {
    if (!present[a]) continue;
    for (int b = 0; b < materials_.size(); ++b)
      if (present[b]) (void)materials_.pair(a, b);
    if (!mesh_.triangles.empty()) (void)materials_.pair(a, wall_material_);
  }
}

void Engine::prepare() {
  check_material_pairs();
  if (!lists_valid_) build_lists();
  if (!forces_valid_) compute_forces();
  if (!energy_.has_reference()) {
    energy_.reset_totals();
    energy_.set_reference(energies().mechanical_j());
  }
}

void Engine::set_time_step(double dt_s) {
  if (!(dt_s > 0 && std::isfinite(dt_s))) throw std::invalid_argument("dem engine: set_time_step(" + value_text(dt_s) + " s): must be > 0");
  opt_.dt_s = dt_s;
}

void Engine::step(long long nsteps) {
  prepare();
  if (nsteps <= 0) return;
  // The steps run in force_pass until a list build is due (the first one opens with its
  // half kick and drift, in the same parallel region; the rebuild test uses the mesh pose
  // at the new time; the last step ends with the closing half kick only).
  time_s_ += opt_.dt_s;
  update_mesh_transform();
  bool open = true;
  for (long long s = 0; s < nsteps;) {
    bool rebuild = false;
    s += force_pass(After::half_kick, nsteps - s, rebuild, open);
    open = false;
    if (rebuild) build_lists();
  }
  // Loads of the last step (the forces the state now holds); with the sums kept, end_of_step
  // has just formed them.
  if (!(wall_book_.keeps_sums() && !mesh_.triangles.empty())) accumulate_wall_loads();
  forces_valid_ = true;
}

void Engine::require_forces(const char* what) const {
  if (!forces_valid_ || !energy_.has_reference())  // (forces are evaluated only by prepare)
    throw std::logic_error(std::string("dem engine: ") + what +
                           " needs the forces of the current state: call prepare() or step() after "
                           "add_particle, set_walls or set_frame");
}

Energies Engine::energies() const {
  if (!forces_valid_) require_forces("energies()");
  double kinetic_t = 0, kinetic_r = 0;
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    kinetic_t += 0.5 * mass_[i] * vel_[i].squaredNorm();
    kinetic_r += 0.5 * omega_[i].squaredNorm() / inv_inertia_[i];
  }
  return energy_.with(kinetic_t, kinetic_r);
}

double Engine::energy_balance_residual_j() const {
  require_forces("energy_balance_residual_j()");
  const Energies e = energies();
  return e.mechanical_j() - energy_.reference_j() - e.wall_work_j - e.body_work_j + e.dissipated_total_j();
}

std::vector<PairContact> Engine::pair_contacts() const {
  if (!pair_forces_kept_)
    throw std::logic_error("dem engine: pair_contacts() needs keep_pair_forces(true) before the force evaluation");
  require_forces("pair_contacts()");
  std::vector<PairContact> out;
  for (std::size_t i = 0; i + 1 < pairs_.offset.size(); ++i)
    for (int p = pairs_.offset[i]; p < pairs_.offset[i + 1]; ++p) {
      const int j = pairs_.j[p];
      const Vec3 d = z_.min_image(Vec3(pos_[i] - pos_[j]));
      const double rs = radius_[i] + radius_[j];
      if (d.squaredNorm() >= rs * rs || !pairs_.active[p]) continue;
      const double dist = d.norm();
      const Vec3 nrm = d / dist;
      const double overlap = rs - dist;
      out.push_back({id_[i], id_[j], pos_[i] - (radius_[i] - 0.5 * overlap) * nrm, -pairs_.share[pairs_.slot[p]].force_n});
    }
  return out;
}

std::vector<WallContact> Engine::wall_contacts() const {
  std::vector<WallContact> out;
  for (std::size_t i = 0; i < pos_.size(); ++i)
    for (int s = 0; s < wall_count_[i]; ++s)
      out.push_back({id_[i], wall_slots_[i][s].triangle, wall_slots_[i][s].point_m, -wall_slots_[i][s].force_n});
  return out;
}

}  // namespace pdrig::sim::dem
