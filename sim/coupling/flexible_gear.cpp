#include "sim/coupling/flexible_gear.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <unsupported/Eigen/MatrixFunctions>

namespace pdrig::sim::coupling {

namespace {

/// Van Loan (IEEE TAC 23, 1978): int_0^h E(s)^T Q E(s) ds with E(s) = exp(A s) is
/// F22^T F12 of exp([[-A^T, Q], [0, A]] h).
Eigen::Matrix4d quadratic_integral(const Eigen::Matrix4d& a, const Eigen::Matrix4d& q, double h) {
  Eigen::Matrix<double, 8, 8> c = Eigen::Matrix<double, 8, 8>::Zero();
  c.topLeftCorner<4, 4>() = -a.transpose();
  c.topRightCorner<4, 4>() = q;
  c.bottomRightCorner<4, 4>() = a;
  const Eigen::Matrix<double, 8, 8> e = (c * h).exp();
  const Eigen::Matrix4d g = e.bottomRightCorner<4, 4>().transpose() * e.topRightCorner<4, 4>();
  return 0.5 * (g + g.transpose());
}

Eigen::Vector2d rotate(double angle, const Eigen::Vector2d& v) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

}  // namespace

FlexibleGear::FlexibleGear(std::shared_ptr<const FlexibleBodyModel> model, std::unique_ptr<DemDamper> inner,
                           const FlexibleGearOptions& o)
    : model_(std::move(model)),
      inner_(std::move(inner)),
      opt_(o),
      integrator_(model_ ? model_->omega_rad_per_s : Eigen::VectorXd(), model_ ? model_->zeta : Eigen::VectorXd(),
                  o.coupling_interval_s) {
  if (!model_) throw std::invalid_argument("flexible gear: no body model");
  const FlexibleBodyModel& m = *model_;
  const double h = o.coupling_interval_s;
  for (Eigen::Index r = 0; r < m.omega_rad_per_s.size(); ++r) {
    const double w = m.omega_rad_per_s[r], z = m.zeta[r];
    Eigen::Matrix4d a = Eigen::Matrix4d::Zero();  // state [q, q', p, p'], p'' = 0
    a(0, 1) = 1;
    a(1, 0) = -w * w;
    a(1, 1) = -2 * z * w;
    a(1, 2) = 1;
    a(2, 3) = 1;
    Eigen::Matrix4d qw = Eigen::Matrix4d::Zero(), qd = Eigen::Matrix4d::Zero();
    qw(1, 2) = qw(2, 1) = 0.5;  // p q'
    qd(1, 1) = 2 * z * w;       // 2 zeta w q'^2
    work_form_.push_back(quadratic_integral(a, qw, h));
    dissipation_form_.push_back(quadratic_integral(a, qd, h));
  }
  per_fe_.resize(m.cavity.wall.triangles.size());
  if (!inner_) return;

  inner_->keep_triangle_loads(true);
  const dem::Engine& eng = inner_->engine();
  const dem::WallMesh& walls = eng.walls();
  const std::vector<dem::Vec3> v = eng.wall_vertices_now();  // co-rotating frame = gear-fixed
  const std::size_t nt = walls.size();
  if (nt == 0) throw std::invalid_argument("flexible gear: the DEM damper has no walls");
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = walls.triangles[t];
    dem_vertices_.push_back({v[tri[0]], v[tri[1]], v[tri[2]]});
    dem_centroid_.push_back((v[tri[0]] + v[tri[1]] + v[tri[2]]) / 3.0);
    dem_normal_.push_back((v[tri[1]] - v[tri[0]]).cross(v[tri[2]] - v[tri[0]]).normalized());
  }
  const auto& eo = eng.options();
  slice_ = eo.periodic_z;
  const double cav_len = m.cavity_z_hi_m - m.cavity_z_lo_m;
  if (slice_) {
    slice_lo_m_ = eo.z_lo_m;
    slice_len_m_ = eo.z_hi_m - eo.z_lo_m;
    if (!(slice_len_m_ > 0) || slice_len_m_ > cav_len * (1 + 1e-9))
      throw std::invalid_argument("flexible gear: DEM slice length " + std::to_string(slice_len_m_) +
                                  " m must be > 0 and at most the FE cavity length " + std::to_string(cav_len) + " m");
    stations_ = o.axial_stations > 0 ? o.axial_stations
                                     : std::max(1, static_cast<int>(std::lround(inner_->load_scale())));
    // The slice must lie on the FE cavity (same x, y): every DEM triangle centroid, moved to
    // the cavity's mid-length, within a quarter element size of the FE cavity surface.
    const double tol = 0.25 * m.spec.gear.mesh_size_m;
    for (std::size_t t = 0; t < nt; ++t) {
      Eigen::Vector3d p = dem_centroid_[t], c;
      p.z() = 0.5 * (m.cavity_z_lo_m + m.cavity_z_hi_m);
      m.locate_cavity_triangle(p, c);
      if ((c - p).norm() > tol)
        throw std::invalid_argument("flexible gear: DEM wall triangle " + std::to_string(t) + " at (" +
                                    std::to_string(p.x()) + ", " + std::to_string(p.y()) + ") m is " +
                                    std::to_string((c - p).norm()) + " m from the FE cavity '" + m.spec.cavity_set +
                                    "' (limit " + std::to_string(tol) + " m): the DEM cavity must sit on it");
    }
  } else {
    // Direct mode: the DEM walls are the FE cavity surface (element ids and corners).
    if (std::abs(inner_->load_scale() - 1) > 1e-9)
      throw std::invalid_argument("flexible gear: DEM walls that are not a periodic slice need load_scale 1");
    for (std::size_t t = 0; t < nt; ++t) {
      std::size_t ft = 0;
      try {
        ft = m.cavity.triangle_of_id(walls.element_ids[t]);
      } catch (const std::out_of_range&) {
        throw std::invalid_argument("flexible gear: DEM wall element id " + std::to_string(walls.element_ids[t]) +
                                    " is not a face of the FE cavity '" + m.spec.cavity_set +
                                    "' (use the FE cavity surface or a periodic slice)");
      }
      const auto& ftri = m.cavity.wall.triangles[ft];
      const Eigen::Vector3d fc =
          (m.cavity.wall.vertices_m[ftri[0]] + m.cavity.wall.vertices_m[ftri[1]] + m.cavity.wall.vertices_m[ftri[2]]) / 3.0;
      if ((fc - dem_centroid_[t]).norm() > 1e-6)
        throw std::invalid_argument("flexible gear: DEM wall element " + std::to_string(walls.element_ids[t]) +
                                    " does not coincide with the FE cavity face of that id");
      direct_triangle_.push_back(static_cast<int>(ft));
    }
  }
  // Modal force of a unit force at each DEM triangle's vertices, mapped as a contact there
  // would be (replicated over the stations in slice mode).
  vertex_modal_ = Eigen::MatrixXd::Zero(m.omega_rad_per_s.size(), static_cast<Eigen::Index>(9 * nt));
  for (std::size_t t = 0; t < nt; ++t)
    for (int vtx = 0; vtx < 3; ++vtx)
      for (int i = 0; i < 3; ++i) {
        place_force(t, dem_vertices_[t][vtx], Eigen::Vector3d::Unit(i));
        Eigen::VectorXd col = Eigen::VectorXd::Zero(m.omega_rad_per_s.size());
        flush_to_modes(col);
        vertex_modal_.col(static_cast<Eigen::Index>(9 * t + 3 * vtx + i)) = col;
      }
  if (o.full_walls && o.elastic_walls) {
    // The adjoint of the load map: the modal force of a unit force e_i at a point is the
    // displacement there per modal coordinate, Phi(x)^T e_i (mean over the station images).
    vertex_shapes_ = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(3 * walls.vertices_m.size()), m.omega_rad_per_s.size());
    std::vector<char> done(walls.vertices_m.size(), 0);
    for (std::size_t t = 0; t < nt; ++t)
      for (int vtx = 0; vtx < 3; ++vtx) {
        const int k = walls.triangles[t][vtx];
        if (done[k]) continue;
        done[k] = 1;
        vertex_shapes_.middleRows(3 * k, 3) = vertex_modal_.middleCols<3>(static_cast<Eigen::Index>(9 * t + 3 * vtx)).transpose();
      }
  }
}

void FlexibleGear::deform_walls(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, double h) {
  const Eigen::VectorXd u0 = vertex_shapes_ * q0, u1 = vertex_shapes_ * q1;
  const std::size_t nv = static_cast<std::size_t>(u0.size() / 3);
  std::vector<dem::Vec3> u(nv), v(nv);
  for (std::size_t k = 0; k < nv; ++k) {
    u[k] = u0.segment<3>(3 * k);
    v[k] = (u1.segment<3>(3 * k) - u0.segment<3>(3 * k)) / h;
  }
  inner_->engine().set_wall_deformation(std::move(u), std::move(v));
}

double FlexibleGear::modal_energy_j() const {
  const auto& w = model_->omega_rad_per_s;
  if (two_way() && q_.size() != w.size()) return 0;  // before the first advance()
  return 0.5 * (q_dot().squaredNorm() + (w.array() * q().array()).matrix().squaredNorm());
}

// One way the body exchanges no work with the lumped gear; two way the modes belong to the
// gear model, which keeps their balance. Either way the loop's bookkeeping (work of the
// damper load on the gear = stored change + dissipated) is the particles'.
double FlexibleGear::stored_energy_j() const { return inner_ ? inner_->stored_energy_j() : 0.0; }

double FlexibleGear::dissipated_j() const { return inner_ ? inner_->dissipated_j() : 0.0; }

Eigen::Vector3d FlexibleGear::centre_of_pressure(std::size_t t, const Eigen::Vector3d& f, const Eigen::Vector3d& mom) const {
  // d in the plane with d x f = tangential part of the moment about the centroid.
  const Eigen::Vector3d& n = dem_normal_[t];
  const double fn = f.dot(n);
  Eigen::Vector3d p = dem_centroid_[t];
  if (std::abs(fn) > 1e-12 * f.norm()) {
    const Eigen::Vector3d mt = mom - mom.dot(n) * n;
    p += n.cross(mt) / fn;
  }
  return closest_point_on_triangle(p, dem_vertices_[t][0], dem_vertices_[t][1], dem_vertices_[t][2]);
}

void FlexibleGear::place_force(std::size_t t, const Eigen::Vector3d& p, const Eigen::Vector3d& f) {
  const FlexibleBodyModel& m = *model_;
  if (!slice_) {
    per_fe_[direct_triangle_[t]].push_back({p, f});
    touched_.push_back(direct_triangle_[t]);
    return;
  }
  // p lies on the slice's triangle: its height in the slice, [0, s], maps into each station.
  const double zr = std::clamp(p.z() - slice_lo_m_, 0.0, slice_len_m_);
  const double cav_len = m.cavity_z_hi_m - m.cavity_z_lo_m;
  const Eigen::Vector3d fk = f / stations_;
  for (int k = 0; k < stations_; ++k) {
    Eigen::Vector3d q(p.x(), p.y(), m.cavity_z_lo_m + (k + zr / slice_len_m_) * cav_len / stations_);
    // At the nearest point of the nearest FE triangle (the FE cavity's flat faces are
    // chords of the DEM's): a function of q alone, so the same point maps the same way
    // whenever it is mapped (the vertex maps and the exact mapping agree).
    Eigen::Vector3d closest;
    const int c = m.locate_cavity_triangle(q, closest);
    per_fe_[c].push_back({closest, fk});
    touched_.push_back(c);
  }
}

Eigen::Vector3d FlexibleGear::flush_to_modes(Eigen::VectorXd& p) {
  const FlexibleBodyModel& m = *model_;
  const int npf = m.cavity.nodes_per_face;
  std::vector<Eigen::Vector3d> x(npf);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int t : touched_) {
    auto& contacts = per_fe_[t];
    if (contacts.empty()) continue;  // already mapped (listed twice)
    for (int k = 0; k < npf; ++k) x[k] = m.mesh.nodes_m[m.cavity.face_nodes[t][k]];
    const auto nodal = fem::equivalent_nodal_forces(x, contacts);
    for (int k = 0; k < npf; ++k) {
      const int li = m.load_index_of_node[m.cavity.face_nodes[t][k]];
      p.noalias() += m.load_shapes.middleRows(3 * li, 3).transpose() * nodal[k];
      sum += nodal[k];
    }
    contacts.clear();
  }
  touched_.clear();
  return sum;
}

Eigen::VectorXd FlexibleGear::particle_modal_force(const std::vector<dem::Vec3>& f, const std::vector<dem::Vec3>& mom,
                                                   double scale, bool exact) {
  const Eigen::Index n = model_->omega_rad_per_s.size();
  Eigen::VectorXd p = Eigen::VectorXd::Zero(n);
  particle_sum_.setZero();
  for (std::size_t t = 0; t < f.size(); ++t) {
    if (f[t].squaredNorm() == 0) continue;
    const Eigen::Vector3d c = centre_of_pressure(t, f[t], mom[t]);
    if (exact) {
      place_force(t, c, f[t] * scale);
      continue;
    }
    // Barycentric weights of the centre of pressure on the DEM triangle.
    const auto& v = dem_vertices_[t];
    const Eigen::Vector3d e1 = v[1] - v[0], e2 = v[2] - v[0], d = c - v[0];
    const double a = e1.dot(e1), b = e1.dot(e2), cc = e2.dot(e2), det = a * cc - b * b;
    const double b1 = (cc * e1.dot(d) - b * e2.dot(d)) / det, b2 = (a * e2.dot(d) - b * e1.dot(d)) / det;
    const Eigen::Vector3d fs = f[t] * scale;
    p.noalias() += vertex_modal_.middleCols<3>(9 * t) * ((1 - b1 - b2) * fs) +
                   vertex_modal_.middleCols<3>(9 * t + 3) * (b1 * fs) + vertex_modal_.middleCols<3>(9 * t + 6) * (b2 * fs);
    particle_sum_ += fs;  // the shape functions sum to 1 at every point
  }
  if (exact) particle_sum_ = flush_to_modes(p);
  return p;
}

Eigen::VectorXd FlexibleGear::mesh_and_base_forces(const GearMotion& g) const {
  const FlexibleBodyModel& m = *model_;
  const double th = g.angle_rad;
  // Mesh force on the driver (0, -W) in inertial axes -> gear-fixed axes.
  const Eigen::Vector2d fg = rotate(-th, Eigen::Vector2d(0, -g.mesh_force_n));
  const Eigen::Vector3d f(fg.x(), fg.y(), 0);
  std::vector<std::pair<int, double>> w;
  m.rim_weights(opt_.pressure_angle_rad - th, w);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(m.omega_rad_per_s.size());
  for (const auto& [i, x] : w) p.noalias() += m.load_shapes.middleRows(3 * i, 3).transpose() * (x * f);
  const Eigen::Vector2d a = rotate(-th, g.centre_acceleration_m_per_s2);
  p -= m.hub_participation.col(0) * a.x() + m.hub_participation.col(1) * a.y() +
       m.hub_participation.col(2) * g.angular_acceleration_rad_per_s2;
  return p;
}

GearMotion FlexibleGear::with_elastic_walls(const GearMotion& g, const Eigen::VectorXd& q_ddot) const {
  GearMotion out = g;
  // Full walls move through their vertices, not the frame.
  if (!opt_.elastic_walls || opt_.full_walls || q_ddot.size() != model_->omega_rad_per_s.size()) return out;
  const Eigen::Matrix<double, 6, 1> r = model_->cavity_rigid_shapes * q_ddot;
  // Point acceleration at the axis origin of the motion t + theta_z z x (x - c).
  const Eigen::Vector3d& c = model_->cavity_centroid_m;
  out.wall_elastic_acceleration_m_per_s2 = r.head<3>() - Eigen::Vector3d(-r[5] * c.y(), r[5] * c.x(), 0);
  out.wall_elastic_angular_acceleration_rad_per_s2 = r[5];
  return out;
}

void FlexibleGear::sample_wall_acceleration(const GearMotion& now) {
  if (!inner_) return;
  Eigen::VectorXd qdd = q_ddot();
  if (qdd.size() != model_->omega_rad_per_s.size()) qdd = Eigen::VectorXd::Zero(model_->omega_rad_per_s.size());
  if (vertex_shapes_.size()) {
    const Eigen::VectorXd a = vertex_shapes_ * qdd;
    inner_->sample_wall_acceleration(now, &a);
  } else {
    inner_->sample_wall_acceleration(with_elastic_walls(now, qdd), nullptr);
  }
}

void FlexibleGear::record_cavity_displacement(const Eigen::VectorXd& q) {
  const FlexibleBodyModel& m = *model_;
  const Eigen::VectorXd u = m.cavity_shapes * q, rest = m.cavity_unfollowed_shapes * q;
  cavity_u_ = 0;
  double followed = 0, unfollowed = 0;
  for (Eigen::Index i = 0; i < u.size(); i += 3) {
    cavity_u_ = std::max(cavity_u_, u.segment<3>(i).norm());
    followed = std::max(followed, (u.segment<3>(i) - rest.segment<3>(i)).norm());
    unfollowed = std::max(unfollowed, rest.segment<3>(i).norm());
  }
  cavity_u_peak_ = std::max(cavity_u_peak_, cavity_u_);
  if (!opt_.elastic_walls) {
    unfollowed = cavity_u_;
    followed = 0;
  } else if (opt_.full_walls) {
    followed = cavity_u_;
    unfollowed = 0;
  }
  followed_peak_ = std::max(followed_peak_, followed);
  unfollowed_peak_ = std::max(unfollowed_peak_, unfollowed);
}

DamperLoad FlexibleGear::advance(const GearMotion& s, const GearMotion& e) {
  const double h = e.t_s - s.t_s;
  if (std::abs(h - opt_.coupling_interval_s) > 1e-9 * opt_.coupling_interval_s)
    throw std::invalid_argument("flexible gear: interval " + std::to_string(h) + " s differs from the coupling interval " +
                                std::to_string(opt_.coupling_interval_s) + " s it was built for");
  auto c0 = std::chrono::steady_clock::now();
  const FlexibleBodyModel& m = *model_;
  const Eigen::Index n = m.omega_rad_per_s.size();
  auto lap = [&] { seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count(); };
  auto particle_modal_force = [&] {
    c0 = std::chrono::steady_clock::now();
    Eigen::VectorXd p = this->particle_modal_force(inner_->mean_triangle_force_n(), inner_->mean_triangle_moment_nm(),
                                                   inner_->load_scale(), opt_.exact_load_mapping);
    lap();
    return p;
  };

  if (two_way()) {
    if (e.modal_q.size() != n || e.modal_q_dot.size() != n || e.modal_q_ddot.size() != n)
      throw std::invalid_argument("flexible gear: two-way coupling needs the gear model's flexible driver "
                                  "(GearPairModel::set_flexible_driver(flexible_driver_modes(...))) with " +
                                  std::to_string(n) + " modes; the gear motion carries " +
                                  std::to_string(e.modal_q.size()));
    // The gear model has advanced the modes over the interval: the DEM follows them.
    if (inner_ && vertex_shapes_.size()) deform_walls(s.modal_q, e.modal_q, h);
    const DamperLoad inner = inner_ ? inner_->advance(with_elastic_walls(s, s.modal_q_ddot),
                                                      with_elastic_walls(e, e.modal_q_ddot))
                                    : DamperLoad{};
    c0 = std::chrono::steady_clock::now();
    q_ = e.modal_q;
    q_dot_ = e.modal_q_dot;
    q_ddot_ = e.modal_q_ddot;
    dissipated_j_ = e.modal_dissipated_j;
    const Eigen::Vector3d corr = -(m.hub_participation.transpose() * q_ddot_);
    correction_.force_n = rotate(e.angle_rad, corr.head<2>());
    correction_.torque_n_m = corr[2];
    sensor_accel_ = m.sensor_shapes * q_ddot_;
    record_cavity_displacement(q_);
    lap();
    DamperLoad out = inner;
    if (inner_) out.modal_force = particle_modal_force();
    return out;
  }
  // One way: the modes first (with the particle load of the previous interval), then the
  // DEM following them, then this interval's particle load for the next one.
  if (p_part_prev_.size() != n) p_part_prev_ = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd p0 = mesh_and_base_forces(s) + p_part_prev_;
  const Eigen::VectorXd p1 = mesh_and_base_forces(e) + p_part_prev_;
  if (!started_) {  // static equilibrium under the first load
    integrator_.set_state((p0.array() / m.omega_rad_per_s.array().square()).matrix(), Eigen::VectorXd::Zero(n));
    started_ = true;
    initial_energy_j_ = modal_energy_j();
    q_ddot_start_ = Eigen::VectorXd::Zero(n);
  }
  const Eigen::VectorXd qd0 = integrator_.q_dot(), q0 = integrator_.q();
  for (Eigen::Index r = 0; r < n; ++r) {
    const Eigen::Vector4d z(integrator_.q()[r], qd0[r], p0[r], (p1[r] - p0[r]) / h);
    work_in_j_ += z.dot(work_form_[r] * z);
    dissipated_j_ += z.dot(dissipation_form_[r] * z);
  }
  integrator_.step(p0, p1);
  const Eigen::VectorXd dqd = integrator_.q_dot() - qd0;
  // Interval mean of -sum L_r q_r'' (exact), less the kept modes' added mass (L^T L) times
  // the mean hub acceleration, which the lumped model carries implicitly (its driver mass
  // and inertia are reduced by it: with_flexible_driver()).
  const Eigen::Vector2d a0 = rotate(-s.angle_rad, s.centre_acceleration_m_per_s2);
  const Eigen::Vector2d a1 = rotate(-e.angle_rad, e.centre_acceleration_m_per_s2);
  const Eigen::Vector3d a_mean(0.5 * (a0.x() + a1.x()), 0.5 * (a0.y() + a1.y()),
                               0.5 * (s.angular_acceleration_rad_per_s2 + e.angular_acceleration_rad_per_s2));
  const Eigen::Vector3d corr =
      -(m.hub_participation.transpose() * dqd) / h - m.hub_participation.transpose() * (m.hub_participation * a_mean);
  correction_.force_n = rotate(0.5 * (s.angle_rad + e.angle_rad), corr.head<2>());
  correction_.torque_n_m = corr[2];
  sensor_accel_ = m.sensor_shapes * integrator_.q_ddot();
  record_cavity_displacement(integrator_.q());
  const Eigen::VectorXd q_ddot_end = integrator_.q_ddot();
  lap();
  if (!inner_) {
    q_ddot_start_ = q_ddot_end;
    return DamperLoad{};
  }
  if (vertex_shapes_.size()) deform_walls(q0, integrator_.q(), h);
  const DamperLoad inner = inner_->advance(with_elastic_walls(s, q_ddot_start_), with_elastic_walls(e, q_ddot_end));
  q_ddot_start_ = q_ddot_end;
  p_part_prev_ = particle_modal_force();
  return inner;
}

std::unique_ptr<FlexibleGear> make_flexible_gear(const config::Params& p, const std::filesystem::path& base_dir,
                                                 std::unique_ptr<DemDamper> inner, double coupling_interval_s,
                                                 const gear::GearPairGeometry& geometry,
                                                 std::shared_ptr<const FlexibleBodyModel> model) {
  const FlexibleBodySpec spec = flexible_body_spec_from_params(p, base_dir);
  if (!model) model = build_flexible_body_model(spec);
  const double rp = geometry.pitch_radius_m(1);
  if (std::abs(model->rim_radius_m - rp) > 0.01 * rp)
    throw config::ConfigError(p.where("gear") + ": rim radius " + std::to_string(model->rim_radius_m) +
                              " m differs from the driver's pitch radius " + std::to_string(rp) +
                              " m of gear_pair.geometry by more than 1 %");
  FlexibleGearOptions o;
  o.coupling_interval_s = coupling_interval_s;
  o.pressure_angle_rad = geometry.working_pressure_angle_rad();
  o.axial_stations = spec.axial_stations;
  o.coupling = spec.two_way ? FlexibleCoupling::two_way : FlexibleCoupling::one_way;
  o.elastic_walls = spec.elastic_walls;
  o.full_walls = spec.full_walls;
  return std::make_unique<FlexibleGear>(std::move(model), std::move(inner), o);
}

}  // namespace pdrig::sim::coupling

namespace pdrig::sim::coupling {

std::shared_ptr<const gear::FlexibleDriverModes> flexible_driver_modes(std::shared_ptr<const FlexibleBodyModel> model,
                                                                       double pressure_angle_rad) {
  if (!model) throw std::invalid_argument("flexible driver modes: no body model");
  auto f = std::make_shared<gear::FlexibleDriverModes>();
  f->omega_rad_per_s = model->omega_rad_per_s;
  f->zeta = model->zeta;
  f->hub_participation = model->hub_participation;
  f->body_mass_kg = model->body_mass_kg;
  f->body_inertia_kg_m2 = model->body_inertia_kg_m2;
  f->mesh_modal_force_per_n = [model, pressure_angle_rad](double theta, Eigen::VectorXd& out) {
    thread_local std::vector<std::pair<int, double>> w;
    model->rim_weights(pressure_angle_rad - theta, w);
    // (0, -1) N in inertial axes, turned into the gear-fixed axes by -theta.
    const Eigen::Vector3d unit(-std::sin(theta), -std::cos(theta), 0);
    out.setZero(model->omega_rad_per_s.size());
    for (const auto& [i, x] : w) out.noalias() += model->load_shapes.middleRows(3 * i, 3).transpose() * (x * unit);
  };
  if (!model->rim_residual_compliance_m_per_n.empty())
    f->mesh_residual_compliance_m_per_n = [model, pressure_angle_rad](double theta) {
      const Eigen::Vector2d unit(-std::sin(theta), -std::cos(theta));  // the line of action, gear-fixed
      return unit.dot(model->rim_residual_compliance(pressure_angle_rad - theta) * unit);
    };
  return f;
}

}  // namespace pdrig::sim::coupling
