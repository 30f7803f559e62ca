// The DEM walls follow the rigid part of the cavity's elastic motion (flexible_gear.hpp (d)).
// Oracle: a free particle (no contact, no gravity, gear at rest at a fixed angle) inside a
// cavity whose walls move rigidly by U(x, t) = t(t) + theta(t) x (x - c) keeps its inertial
// position, so its displacement relative to the walls is -(U(x_p, T) - U(x_p, 0) -
// U'(x_p, 0) T); here U(0) = U'(0) = 0 (the body starts at rest under zero load). U is fitted
// here independently of the code: weighted least squares of the cavity nodes' displacement
// (from the body's modal state) over (t, theta), solved by QR of the stacked system, weights
// = the area each node gets from its faces. Only t and theta_z are followed (the DEM frame
// turns about the gear axis only), so the oracle drops theta_x, theta_y.
// Drive: a mesh force W0 (1 - cos 2 pi f t) / 2 at f = f_1 / 4 (f_1 the first clamped mode)
// over two periods, 400 coupling intervals per period. The DEM sees the interval means of
// the acceleration, piecewise constant: a displacement error of order (2 pi / 400)^2 / 12
// ~ 2e-5 relative, plus the half-step lag of the frame update (bound in the test), checked
// at every interval end. With elastic_walls off the particle must not move.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include <Eigen/QR>

#include "sim/coupling/dem_damper.hpp"
#include "sim/coupling/flexible_gear.hpp"
#include "tests/verification/dem/dem_setup.hpp"

using namespace pdrig::sim;

namespace {

std::shared_ptr<const coupling::FlexibleBodyModel> coarse_model() {
  static std::shared_ptr<const coupling::FlexibleBodyModel> m;
  if (!m) {
    coupling::FlexibleBodySpec s;
    s.gear = fem::load_gear_body(std::string(PDRIG_SOURCE_DIR) + "/config/fem/paper-gear.json");
    s.gear.mesh_size_m = 0.035;
    s.material = {2.1e11, 0.3, 7850};
    s.modes = 12;
    s.damping_ratio = 0.02;
    s.sensor_point_m = {0, 0.15, 0.065};
    m = coupling::build_flexible_body_model(s);
  }
  return m;
}

// A DEM engine whose walls are the FE cavity surface itself (direct mode): real tungsten on
// the wall material, restitution 0.5, friction 0.3, rolling resistance 0.01, no gravity.
std::unique_ptr<dem::Engine> cavity_engine(const coupling::FlexibleBodyModel& model, double dt_s) {
  dem::EngineOptions eo;
  eo.dt_s = dt_s;
  eo.skin_m = 0.0005;
  auto eng = std::make_unique<dem::Engine>(pdrig::test::dem::rig_materials(0.5, 0.3, 0.01),
                                           pdrig::test::dem::law("hertz_mindlin"), eo);
  dem::WallMesh walls;
  walls.vertices_m = model.cavity.wall.vertices_m;
  walls.triangles = model.cavity.wall.triangles;
  walls.element_ids = model.cavity.wall.element_ids;
  eng->set_walls(walls, 1);
  return eng;
}

struct FreeParticleRun {
  double worst_error_m = 0;      // max over the interval ends of |particle displacement - oracle|
  double worst_moved_m = 0;      // max |particle displacement|
  double peak_m = 0;             // max |oracle|
  double peak_speed_m_per_s = 0; // max |oracle'| (finite differences over an interval)
  double interval_s = 0, dem_dt_s = 0;
};

// Rigid fit (t, theta about c) of the cavity displacement, independent of the model's own.
Eigen::Matrix<double, 6, 1> fit(const coupling::FlexibleBodyModel& m, const Eigen::VectorXd& u, const Eigen::Vector3d& c) {
  std::vector<double> w(m.cavity_nodes.size(), 0.0);
  std::map<int, std::size_t> pos;
  for (std::size_t i = 0; i < m.cavity_nodes.size(); ++i) pos[m.cavity_nodes[i]] = i;
  for (std::size_t f = 0; f < m.cavity.face_nodes.size(); ++f) {
    const auto& tri = m.cavity.wall.triangles[f];
    const auto& v = m.cavity.wall.vertices_m;
    const double area = 0.5 * (v[tri[1]] - v[tri[0]]).cross(v[tri[2]] - v[tri[0]]).norm();
    for (int k = 0; k < m.cavity.nodes_per_face; ++k) w[pos.at(m.cavity.face_nodes[f][k])] += area / m.cavity.nodes_per_face;
  }
  const Eigen::Index n = static_cast<Eigen::Index>(m.cavity_nodes.size());
  Eigen::MatrixXd a(3 * n, 6);
  Eigen::VectorXd b(3 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d d = m.mesh.nodes_m[m.cavity_nodes[i]] - c;
    const double s = std::sqrt(w[i]);
    for (int r = 0; r < 3; ++r) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[r] = 1;
      a.row(3 * i + r).head<3>() = s * e.transpose();
      // (theta x d)_r = sum_k theta_k (e_k x d)_r
      for (int k = 0; k < 3; ++k) a(3 * i + r, 3 + k) = s * Eigen::Vector3d::Unit(k).cross(d)[r];
      b[3 * i + r] = s * u[3 * i + r];
    }
  }
  return a.colPivHouseholderQr().solve(b);
}

FreeParticleRun run(bool elastic_walls) {
  const auto model = coarse_model();
  const double f = model->omega_rad_per_s[0] / (2 * M_PI) / 4, h = 1 / (f * 400), angle = 0.7, w0 = 2e4;
  // Engine: one tungsten sphere, walls = the FE cavity surface itself (direct mode).
  auto eng = cavity_engine(*model, h / 4);
  const dem::WallMesh& walls = eng->walls();
  // Area centroid of the cavity wall (computed here), then a point off it.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double area = 0;
  for (const auto& t : walls.triangles) {
    const auto& v = walls.vertices_m;
    const double a = 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm();
    c += a * (v[t[0]] + v[t[1]] + v[t[2]]) / 3.0;
    area += a;
  }
  c /= area;
  const Eigen::Vector3d xp = c + Eigen::Vector3d(0.012, -0.008, 0.03);
  eng->add_particle({xp, dem::Vec3::Zero(), dem::Vec3::Zero(), 0.001, 0});
  dem::FrameMotion fm;
  fm.kind = dem::FrameKind::co_rotating;
  fm.prescribed = true;
  fm.angle_rad = angle;
  eng->set_frame(fm);
  coupling::FlexibleGearOptions o;
  o.coupling_interval_s = h;
  o.pressure_angle_rad = 20 * M_PI / 180;
  o.elastic_walls = elastic_walls;
  coupling::FlexibleGear body(model, std::make_unique<coupling::DemDamper>(std::move(eng), 1.0), o);
  FreeParticleRun out;
  auto motion = [&](double t) {
    coupling::GearMotion g;
    g.t_s = t;
    g.angle_rad = angle;
    g.mesh_force_n = w0 * 0.5 * (1 - std::cos(2 * M_PI * f * t));
    return g;
  };
  auto rigid_at_particle = [&] {
    const auto r = fit(*model, model->cavity_shapes * body.q(), c);
    return Eigen::Vector3d(r.head<3>() + Eigen::Vector3d(0, 0, r[5]).cross(xp - c));
  };
  out.interval_s = h;
  out.dem_dt_s = h / 4;
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  for (int i = 0; i < 800; ++i) {
    body.advance(motion(i * h), motion((i + 1) * h));
    const Eigen::Vector3d u = rigid_at_particle();
    const Eigen::Vector3d moved = body.inner()->engine().position(0) - xp;
    out.peak_m = std::max(out.peak_m, u.norm());
    out.peak_speed_m_per_s = std::max(out.peak_speed_m_per_s, (u - last).norm() / h);
    out.worst_error_m = std::max(out.worst_error_m, (moved + u).norm());
    out.worst_moved_m = std::max(out.worst_moved_m, moved.norm());
    last = u;
  }
  return out;
}

}  // namespace

TEST(ElasticWalls, free_particle_sees_the_cavity_wall_move_by_its_fitted_rigid_motion) {
  const FreeParticleRun r = run(true);
  ASSERT_GT(r.peak_m, 1e-8) << "the mesh force should move the cavity wall";
  // The frame update of an interval reaches the particle after the first half kick, which
  // still uses the previous interval's acceleration: a lag of dt/2, a displacement error
  // up to (dt / 2) max|U'|; bound: twice that, plus the 2e-5 of the piecewise-constant
  // acceleration with margin.
  const double bound = r.dem_dt_s * r.peak_speed_m_per_s + 1e-4 * r.peak_m;
  std::printf("worst |particle - oracle| %.3g nm over the run (bound %.3g nm); peak %.3g um, peak speed %.3g mm/s\n",
              1e9 * r.worst_error_m, 1e9 * bound, 1e6 * r.peak_m, 1e3 * r.peak_speed_m_per_s);
  EXPECT_LT(r.worst_error_m, bound);
  EXPECT_LT(bound, 0.02 * r.peak_m);  // the check is a real one
}

TEST(ElasticWalls, with_elastic_walls_off_the_free_particle_stays) {
  const FreeParticleRun r = run(false);
  EXPECT_LT(r.worst_moved_m, 1e-9 * r.peak_m);
}

// The model's own fit reproduces an exactly rigid field (translation and rotation about
// an arbitrary axis through the centroid) to round-off, and leaves nothing unfollowed of
// a rigid translation plus a rotation about z.
TEST(ElasticWalls, cavity_rigid_fit_recovers_a_rigid_field) {
  const auto model = coarse_model();
  const Eigen::Vector3d t(1e-6, -2e-6, 0.5e-6), th(3e-5, -1e-5, 2e-5);
  Eigen::VectorXd u(3 * model->cavity_nodes.size());
  for (std::size_t i = 0; i < model->cavity_nodes.size(); ++i)
    u.segment<3>(3 * i) = t + th.cross(model->mesh.nodes_m[model->cavity_nodes[i]] - model->cavity_centroid_m);
  const auto r = model->fit_cavity_rigid_motion(u);
  EXPECT_LT((r.head<3>() - t).norm(), 1e-12);
  EXPECT_LT((r.tail<3>() - th).norm(), 1e-10);
}

// ---- elastic_walls = "full" (flexible_gear.hpp (d) FULL): walls that deform with the body ----
// The body (two way, so the modal state is the one handed in: prescribed here) moves in one
// mode, q_r(t) = A (1 - cos 2 pi f t) / 2 from rest (smooth: q' = 0 at the start), no other.
// A tungsten sphere (real stiffness, restitution 0.5, friction 0.3, rolling resistance 0.01)
// rests on the face of the FE cavity farthest from the gear axis (gear at rest), pressed onto
// it along the face's normal by a field of 1000 m/s^2 (the centrifugal field at 0.1 m and 950
// rpm, here as gravity along the normal, so no part of it runs along the face: F0 = m 1000
// m/s^2 = 0.081 N, a static Hertz overlap of about 0.1 um). The mode is scaled to move that
// face by 1 um along its normal at f = 200 Hz, two decades below the contact's resonance
// (about 20 kHz): the wall accelerates at up to 1e-6 (2 pi f)^2 = 1.6 m/s^2 against the
// field's 1000 m/s^2, so the sphere stays on it. (The rolling book's chatter, docs/bed-
// response.md, is mu_r R F0 |dw| dt per step with |dw| ~ mu_r R F0 dt / I: about 1e-11 J over
// the run, 1e-4 of the walls' work.)
// Oracles, at every interval end:
//  - every DEM wall vertex sits at its rest position + the FE body's displacement of its node,
//    cavity_shapes q (the model's nodal shapes, not the load-map adjoint the code uses), to the
//    round-off of positions of 0.2 m (4 ulp) plus 1e-13 of the displacement;
//  - the sphere follows the wall: its displacement from the settled position equals the wall's
//    at the contact (the mean of the face's three nodal displacements: the sphere sits over the
//    face's centroid), within the change of its static Hertz overlap over the measured range of
//    the contact force (the wall's acceleration changes it) plus 1e-3 of the amplitude for the
//    tangential spring's give under the wall's tangential acceleration (m a / k_t ~ 1e-10 m) and
//    what is left of the settling after 2 ms (restitution 0.5: 40 contact periods of 50 us).
//    Measured: 0.18 nm of 1.28 um (bound 1.4 nm);
//  - the DEM's energy balance over the motion (KE + elastic change = wall work + body work -
//    dissipated) closes within 1 % of the walls' work, which is -F0 u_n, about -8e-8 J: walls
//    left out of the contact velocity (rigid walls jumping per step) leave all of it unbalanced.
namespace {

struct FullWallRun {
  double worst_vertex_error_m = 0, vertex_bound_m = 0, peak_wall_m = 0;
  double worst_follow_error_m = 0, peak_contact_m = 0, follow_bound_m = 0;
  double wall_work_j = 0, body_work_j = 0, residual_j = 0, dissipated_j = 0;
};

FullWallRun run_full_walls() {
  const auto model = coarse_model();
  const auto& wall = model->cavity.wall;
  const Eigen::Index n = model->omega_rad_per_s.size();
  std::map<int, std::size_t> cav;  // volume node -> cavity_nodes index
  for (std::size_t i = 0; i < model->cavity_nodes.size(); ++i) cav[model->cavity_nodes[i]] = i;
  auto nodal = [&](int vertex) { return model->cavity_shapes.middleRows(3 * cav.at(model->cavity.vertex_node[vertex]), 3); };

  // The face farthest from the gear axis near mid-length, its inward normal (towards the cavity axis).
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : wall.vertices_m) c += v;
  c /= static_cast<double>(wall.vertices_m.size());
  std::size_t face = 0;
  double best = -1;
  for (std::size_t t = 0; t < wall.triangles.size(); ++t) {
    const auto& tv = wall.triangles[t];
    const Eigen::Vector3d g = (wall.vertices_m[tv[0]] + wall.vertices_m[tv[1]] + wall.vertices_m[tv[2]]) / 3.0;
    const double score = g.head<2>().norm() - 10 * std::abs(g.z() - c.z());
    if (score > best) best = score, face = t;
  }
  const auto& fv = wall.triangles[face];
  const Eigen::Vector3d centroid = (wall.vertices_m[fv[0]] + wall.vertices_m[fv[1]] + wall.vertices_m[fv[2]]) / 3.0;
  Eigen::Vector3d nrm = (wall.vertices_m[fv[1]] - wall.vertices_m[fv[0]]).cross(wall.vertices_m[fv[2]] - wall.vertices_m[fv[0]]).normalized();
  if (nrm.dot(Eigen::Vector3d(c.x(), c.y(), centroid.z()) - centroid) < 0) nrm = -nrm;
  // The mode that moves the face most along its normal, scaled to 1 um there.
  const Eigen::MatrixXd face_shape = (nodal(fv[0]) + nodal(fv[1]) + nodal(fv[2])) / 3.0;  // 3 x modes
  Eigen::Index mode = 0;
  (nrm.transpose() * face_shape).cwiseAbs().maxCoeff(&mode);
  const double amp = 1e-6 / std::abs(nrm.dot(face_shape.col(mode)));

  const double radius = 0.001, field = 1000, f = 200;
  const double t_r = dem::rayleigh_time_s(radius, 3.24e11, 0.28, 19350);
  dem::EngineOptions eo;
  eo.dt_s = 0.2 * t_r;
  eo.skin_m = 0.0005;
  eo.gravity_m_per_s2 = -field * nrm;  // onto the face (gear at rest at angle 0: frame = inertial axes)
  auto eng = std::make_unique<dem::Engine>(pdrig::test::dem::rig_materials(0.5, 0.3, 0.01),
                                           pdrig::test::dem::law("hertz_mindlin"), eo);
  dem::WallMesh walls;
  walls.vertices_m = wall.vertices_m;
  walls.triangles = wall.triangles;
  walls.element_ids = wall.element_ids;
  eng->set_walls(walls, 1);
  eng->add_particle({centroid + radius * nrm, dem::Vec3::Zero(), dem::Vec3::Zero(), radius, 0});
  dem::FrameMotion fm;
  fm.kind = dem::FrameKind::co_rotating;
  fm.prescribed = true;
  eng->set_frame(fm);
  const int steps = 10;
  const double h = steps * eo.dt_s;
  coupling::FlexibleGearOptions o;
  o.coupling_interval_s = h;
  o.pressure_angle_rad = 20 * M_PI / 180;
  o.coupling = coupling::FlexibleCoupling::two_way;
  o.full_walls = true;
  coupling::FlexibleGear body(model, std::make_unique<coupling::DemDamper>(std::move(eng), 1.0), o);
  const dem::Engine& e = body.inner()->engine();

  const double settle_s = 0.002, motion_s = 0.5 / f;  // the wall moves out over half a period
  auto q_of = [&](double t) {
    const double s = std::max(0.0, t - settle_s), p = 2 * M_PI * f;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(n), qd = q, qdd = q;
    q[mode] = amp * 0.5 * (1 - std::cos(p * s));
    qd[mode] = t > settle_s ? amp * 0.5 * p * std::sin(p * s) : 0.0;
    qdd[mode] = t > settle_s ? amp * 0.5 * p * p * std::cos(p * s) : 0.0;
    return std::array<Eigen::VectorXd, 3>{q, qd, qdd};
  };
  auto motion = [&](double t) {
    coupling::GearMotion g;
    g.t_s = t;
    const auto q = q_of(t);
    g.modal_q = q[0];
    g.modal_q_dot = q[1];
    g.modal_q_ddot = q[2];
    return g;
  };
  FullWallRun out;
  const double max_x = 0.2;  // |vertex coordinates| < 0.2 m (the cavity at 0.1 m, 35 mm radius)
  out.vertex_bound_m = 4 * (std::nextafter(max_x, 1.0) - max_x);
  const long long settle_n = std::llround(settle_s / h), total = settle_n + std::llround(motion_s / h);
  Eigen::Vector3d x0 = Eigen::Vector3d::Zero();
  dem::Energies e0;
  double res0 = 0, fn_max = 0, fn_min = INFINITY;
  for (long long i = 0; i < total; ++i) {
    const double t1 = (i + 1) * h;
    body.advance(motion(i * h), motion(t1));
    if (i + 1 == settle_n) {
      x0 = e.position(0);
      e0 = e.energies();
      res0 = e.energy_balance_residual_j();
    }
    const Eigen::VectorXd q = q_of(t1)[0];
    double worst = 0, peak = 0;
    for (std::size_t k = 0; k < wall.vertices_m.size(); ++k) {
      const Eigen::Vector3d u = nodal(static_cast<int>(k)) * q;
      peak = std::max(peak, u.norm());
      worst = std::max(worst, (Eigen::Vector3d(e.walls().vertices_m[k]) - wall.vertices_m[k] - u).norm());
    }
    out.peak_wall_m = std::max(out.peak_wall_m, peak);
    out.worst_vertex_error_m = std::max(out.worst_vertex_error_m, worst - 1e-13 * peak);
    if (i + 1 >= settle_n) {
      const Eigen::Vector3d uc = face_shape * q;
      out.peak_contact_m = std::max(out.peak_contact_m, uc.norm());
      out.worst_follow_error_m = std::max(out.worst_follow_error_m, (Eigen::Vector3d(e.position(0)) - x0 - uc).norm());
      const auto wc = e.wall_contacts();
      const double fn = wc.empty() ? 0.0 : -Eigen::Vector3d(wc[0].force_on_wall_n).dot(nrm);
      fn_max = std::max(fn_max, fn);
      fn_min = std::min(fn_min, fn);
    }
  }
  // Static overlap d = (3 F / (4 E* sqrt(R)))^(2/3) changes with the contact force; the force
  // range over the motion (measured) bounds that change: |d(F_max) - d(F_min)|.
  const double es = 1 / ((1 - 0.28 * 0.28) / 3.24e11 + (1 - 0.33 * 0.33) / 7.1e10);
  auto overlap = [&](double fn) { return std::pow(3 * std::max(fn, 0.0) / (4 * es * std::sqrt(radius)), 2.0 / 3.0); };
  out.follow_bound_m = std::abs(overlap(fn_max) - overlap(fn_min)) + 1e-3 * out.peak_contact_m;
  const dem::Energies e1 = e.energies();
  out.wall_work_j = e1.wall_work_j - e0.wall_work_j;
  out.body_work_j = e1.body_work_j - e0.body_work_j;
  out.dissipated_j = e1.dissipated_total_j() - e0.dissipated_total_j();
  out.residual_j = e.energy_balance_residual_j() - res0;
  std::printf("mode %ld x %.3g; contact force %.4g..%.4g N; vertices: worst %.3g m (bound %.3g m), peak %.3g um; "
              "sphere: worst %.3g nm (bound %.3g nm) of %.3g um; walls %.4g J, body %.4g J, dissipated %.3g J, "
              "residual %.3g J\n",
              static_cast<long>(mode), amp, fn_min, fn_max, out.worst_vertex_error_m, out.vertex_bound_m,
              1e6 * out.peak_wall_m, 1e9 * out.worst_follow_error_m, 1e9 * out.follow_bound_m, 1e6 * out.peak_contact_m,
              out.wall_work_j, out.body_work_j, out.dissipated_j, out.residual_j);
  return out;
}

}  // namespace

TEST(FlexibleFullWalls, wall_vertices_follow_the_nodal_displacements_and_a_resting_sphere_follows_the_wall) {
  const FullWallRun r = run_full_walls();
  ASSERT_GT(r.peak_contact_m, 0.9e-6);  // the face moved its micrometre
  EXPECT_LT(r.worst_vertex_error_m, r.vertex_bound_m);
  EXPECT_LT(r.worst_follow_error_m, r.follow_bound_m);
  EXPECT_LT(r.follow_bound_m, 0.05 * r.peak_contact_m);  // the check is a real one
  ASSERT_LT(r.wall_work_j, -1e-8);  // the wall retreats under the pressed sphere
  EXPECT_LT(std::abs(r.residual_j), 0.01 * std::abs(r.wall_work_j));
}

// ---- Gamma by component from the cavity wall (sim/coupling/wall_gamma.hpp) with elastic walls ----
// The body two way, its modal accelerations prescribed (q'' = 50 in the first mode, 20 in the
// third, q = q' = 0), the gear at rest (angle 0.7, no speed, no centre motion): the wall's
// acceleration is its elastic one alone. Oracles, computed here from the model's nodal shapes
// (cavity_shapes, not the load-map adjoint the code uses) and this test's own rigid fit:
//  - "full": each DEM vertex accelerates with its FE node, a_k = cavity_shapes(node k) q'';
//  - "rigid_part": the DEM walls follow the fit's translation t'' and rotation theta_z'' about
//    the cavity centroid, a_k = t'' + theta_z'' z x (p_k - c) (tilt not followed);
// each turned into radial (e_r from the gear axis to the wall's area centroid), tangential and
// axial components, RMS over the vertices weighted by a third of their triangles' area. The
// full-wall vertices sit on the FE nodes, where the shape functions are exact (1e-12); the
// rigid fit is the same weighted least squares solved another way (QR here): 1e-9.
namespace {

struct GammaOracle {
  Eigen::Vector3d rms = Eigen::Vector3d::Zero(), peak = Eigen::Vector3d::Zero();
};

GammaOracle gamma_of(const dem::WallMesh& walls, const std::vector<Eigen::Vector3d>& a) {
  std::vector<double> w(walls.vertices_m.size(), 0.0);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double area = 0;
  for (const auto& t : walls.triangles) {
    const auto& v = walls.vertices_m;
    const double s = 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm();
    for (int k : t) w[k] += s / 3;
    c += s * (v[t[0]] + v[t[1]] + v[t[2]]).head<2>() / 3.0;
    area += s;
  }
  const Eigen::Vector2d er = c.normalized(), et(-er.y(), er.x());
  GammaOracle g;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Eigen::Vector3d comp(a[k].head<2>().dot(er), a[k].head<2>().dot(et), a[k].z());
    g.rms += w[k] * comp.cwiseAbs2();
    g.peak = g.peak.cwiseMax(comp.cwiseAbs());
  }
  g.rms = (g.rms / area).cwiseSqrt();
  return g;
}

coupling::WallGamma sampled_gamma(bool full, const Eigen::VectorXd& qdd) {
  const auto model = coarse_model();
  const Eigen::Index n = model->omega_rad_per_s.size();
  auto eng = cavity_engine(*model, 1e-6);
  eng->add_particle({model->cavity_centroid_m, dem::Vec3::Zero(), dem::Vec3::Zero(), 0.001, 0});
  dem::FrameMotion fm;
  fm.kind = dem::FrameKind::co_rotating;
  fm.prescribed = true;
  fm.angle_rad = 0.7;
  eng->set_frame(fm);
  auto damper = std::make_unique<coupling::DemDamper>(std::move(eng), 1.0);
  damper->measure_wall_gamma(0.0, 0.3);
  coupling::FlexibleGearOptions o;
  o.coupling_interval_s = 4e-6;
  o.pressure_angle_rad = 20 * M_PI / 180;
  o.coupling = coupling::FlexibleCoupling::two_way;
  o.full_walls = full;
  coupling::FlexibleGear body(model, std::move(damper), o);
  auto motion = [&](double t, const Eigen::VectorXd& a) {
    coupling::GearMotion g;
    g.t_s = t;
    g.angle_rad = 0.7;
    g.modal_q = Eigen::VectorXd::Zero(n);
    g.modal_q_dot = Eigen::VectorXd::Zero(n);
    g.modal_q_ddot = a;
    return g;
  };
  const coupling::GearMotion end = motion(4e-6, qdd);
  body.advance(motion(0, Eigen::VectorXd::Zero(n)), end);
  body.sample_wall_acceleration(end);
  const auto w = body.wall_gamma();
  EXPECT_TRUE(w);
  return w ? *w : coupling::WallGamma{};
}

// q'' = 50 in the first mode, 20 in the third.
Eigen::VectorXd prescribed_qdd(const coupling::FlexibleBodyModel& m) {
  Eigen::VectorXd qdd = Eigen::VectorXd::Zero(m.omega_rad_per_s.size());
  qdd[0] = 50;
  qdd[2] = 20;
  return qdd;
}

// The sampled Gamma of full or rigid-part walls against the oracle's, from the oracle's
// acceleration a of each cavity wall vertex, within `rel` of their size.
void expect_gamma(const char* what, bool full, const std::vector<Eigen::Vector3d>& a, double rel) {
  const auto model = coarse_model();
  dem::WallMesh walls;
  walls.vertices_m = model->cavity.wall.vertices_m;
  walls.triangles = model->cavity.wall.triangles;
  const GammaOracle g = gamma_of(walls, a);
  const coupling::WallGamma w = sampled_gamma(full, prescribed_qdd(*model));
  std::printf("%s: RMS radial / tangential / axial %.4g / %.4g / %.4g m/s^2 (oracle %.4g / %.4g / %.4g)\n", what,
              w.radial_rms_m_per_s2, w.tangential_rms_m_per_s2, w.axial_rms_m_per_s2, g.rms[0], g.rms[1], g.rms[2]);
  ASSERT_GT(g.rms.norm(), 1e-3);
  EXPECT_EQ(w.samples, 1);
  EXPECT_NEAR(w.radial_rms_m_per_s2, g.rms[0], rel * g.rms.norm());
  EXPECT_NEAR(w.tangential_rms_m_per_s2, g.rms[1], rel * g.rms.norm());
  EXPECT_NEAR(w.axial_rms_m_per_s2, g.rms[2], rel * g.rms.norm());
  EXPECT_NEAR(w.radial_peak_m_per_s2, g.peak[0], rel * g.peak.norm());
  EXPECT_NEAR(w.axial_peak_m_per_s2, g.peak[2], rel * g.peak.norm());
}

}  // namespace

TEST(ElasticWalls, wall_gamma_takes_each_vertexs_nodal_acceleration_with_full_walls) {
  const auto model = coarse_model();
  const Eigen::VectorXd qdd = prescribed_qdd(*model);
  std::map<int, std::size_t> cav;  // volume node -> cavity_nodes index
  for (std::size_t i = 0; i < model->cavity_nodes.size(); ++i) cav[model->cavity_nodes[i]] = i;
  std::vector<Eigen::Vector3d> a(model->cavity.wall.vertices_m.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    a[k] = model->cavity_shapes.middleRows(3 * cav.at(model->cavity.vertex_node[k]), 3) * qdd;
  expect_gamma("full walls", true, a, 1e-12);
}

TEST(ElasticWalls, wall_gamma_takes_the_fitted_rigid_motion_with_rigid_part_walls) {
  const auto model = coarse_model();
  const Eigen::Vector3d& c = model->cavity_centroid_m;
  const auto r = fit(*model, model->cavity_shapes * prescribed_qdd(*model), c);
  const auto& v = model->cavity.wall.vertices_m;
  std::vector<Eigen::Vector3d> a(v.size());
  for (std::size_t k = 0; k < a.size(); ++k) a[k] = r.head<3>() + Eigen::Vector3d(0, 0, r[5]).cross(v[k] - c);
  expect_gamma("rigid-part walls", false, a, 1e-9);
}
