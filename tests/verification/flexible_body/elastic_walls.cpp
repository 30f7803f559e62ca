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
  dem::EngineOptions eo;
  eo.dt_s = h / 4;
  eo.skin_m = 0.0005;
  auto eng = std::make_unique<dem::Engine>(pdrig::test::dem::rig_materials(0.5, 0.3, 0.01),
                                           pdrig::test::dem::law("hertz_mindlin"), eo);
  dem::WallMesh walls;
  walls.vertices_m = model->cavity.wall.vertices_m;
  walls.triangles = model->cavity.wall.triangles;
  walls.element_ids = model->cavity.wall.element_ids;
  eng->set_walls(walls, 1);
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
