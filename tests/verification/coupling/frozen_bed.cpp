// The frozen bed (sim/coupling/frozen_bed.hpp), the study's "added mass and inertia only"
// control, against the rigid-body closed forms. A glued bed of mass M, first moment
// M r_cm and axial inertia J = sum m_i rho_i^2 + sum 2/5 m_i R_i^2 (spheres), riding a gear
// whose centre accelerates by a_c, turning at theta, w, w' about z, pushes on its walls with
// (d'Alembert, inertial axes, c = R(theta) r_cm)
//     F = M (g - a_c) + M w^2 c + w' M (c_y, -c_x)          (weight, centrifugal, Euler)
//     T_z = (c x M (g - a_c))_z - w' J                       (the bed's moment; added inertia)
// and carries, in the inertial frame, the kinetic energy 1/2 J w^2 (centre at rest). The
// coupled loop's frozen bed (DemDamper::freeze_bed) leaves the Euler terms out (w' = 0: fed back
// explicitly they are unstable, frozen_bed.hpp), so through DemDamper the w' terms must be
// absent while FrozenBed::load itself carries them. The
// damper: a 70 mm tube at r_c = 0.10 m (96 facets), five 2 mm tungsten spheres at given
// places inside (their masses rho 4/3 pi R^3 from the density, not from the engine).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/coupling/dem_damper.hpp"

using namespace pdrig::sim;
using std::numbers::pi;

namespace {

constexpr double kRc = 0.10, kR = 0.035, kRadius = 0.001, kRho = 19350, kRate = 6400;
const double kMass = kRho * 4.0 / 3.0 * pi * kRadius * kRadius * kRadius;
const double kPlaces[5][3] = {{kRc + 0.03, 0.0, 0.003}, {kRc + 0.02, 0.015, 0.005}, {kRc - 0.01, -0.02, 0.006},
                              {kRc + 0.025, -0.01, 0.004}, {kRc, 0.0, 0.005}};

std::unique_ptr<coupling::DemDamper> tube_with_spheres(double g) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& p : kPlaces) list.push_back({{"position_m", {p[0], p[1], p[2]}}});
  const nlohmann::json j = {
      {"materials",
       {{{"name", "tungsten"}, {"youngs_modulus_pa", 3.24e11}, {"poisson_ratio", 0.28}, {"density_kg_per_m3", kRho}},
        {{"name", "aluminium"}, {"youngs_modulus_pa", 7.1e10}, {"poisson_ratio", 0.33}, {"density_kg_per_m3", 2810}}}},
      {"interactions",
       {{{"materials", {"tungsten", "tungsten"}}, {"restitution", 0.5}, {"sliding_friction", 0.4}, {"rolling_friction", 0.01}},
        {{"materials", {"tungsten", "aluminium"}}, {"restitution", 0.5}, {"sliding_friction", 0.3}, {"rolling_friction", 0.01}}}},
      {"contact", {{"model", "hertz_mindlin"}}},
      {"stiffness_scale", 0.001},
      {"time_step", {{"rayleigh_fraction", 0.2}}},
      {"skin_m", 0.0004},
      {"resort_interval", 20},
      {"gravity_m_per_s2", {0, -g, 0}},
      {"walls",
       {{"material", "aluminium"}, {"kind", "capped_cylinder"}, {"radius_m", kR}, {"length_m", 0.01},
        {"base_centre_m", {kRc, 0, 0}}, {"segments", 96}, {"axial_divisions", 2}, {"caps", false}}},
      {"particles", {{"material", "tungsten"}, {"source", "list"}, {"radius_m", kRadius}, {"list", list}}}};
  auto setup = coupling::make_dem_damper(j, "frozen_bed test", ".", 300, std::nullopt, 1 / kRate, 4, 0.01);
  return std::move(setup.damper);
}

struct Sums {
  double mass = 0, inertia = 0;
  double mx = 0, my = 0;
};
Sums bed_sums() {
  Sums s;
  for (const auto& p : kPlaces) {
    s.mass += kMass;
    s.mx += kMass * p[0];
    s.my += kMass * p[1];
    s.inertia += kMass * (p[0] * p[0] + p[1] * p[1]) + 0.4 * kMass * kRadius * kRadius;
  }
  return s;
}

// The gear at time t: angle th0 + w0 t + alpha t^2 / 2, centre accelerating by a_c.
coupling::GearMotion gear_at(double t, double w0, double alpha, const Eigen::Vector2d& a_c) {
  coupling::GearMotion m;
  m.t_s = t;
  m.angle_rad = w0 * t + 0.5 * alpha * t * t;
  m.speed_rad_per_s = w0 + alpha * t;
  m.angular_acceleration_rad_per_s2 = alpha;
  m.centre_acceleration_m_per_s2 = a_c;
  return m;
}

// Over `intervals` coupling intervals the frozen load must equal the closed form at the
// interval's mid angle and mean speed (the means the coupling holds over an interval).
void expect_rigid_body_load(double g, double w0, double alpha, const Eigen::Vector2d& a_c) {
  auto d = tube_with_spheres(g);
  ASSERT_EQ(d->particles(), 5u);
  d->freeze_bed();
  ASSERT_TRUE(d->frozen());
  EXPECT_NEAR(d->frozen_bed()->mass_kg(), 5 * kMass, 1e-12 * kMass);
  const Sums s = bed_sums();
  EXPECT_NEAR(d->frozen_bed()->axial_inertia_kg_m2(), s.inertia, 1e-12 * s.inertia);
  const double dt = 4 * d->engine().dt_s();
  const double e0 = d->dissipated_j();
  for (int k = 0; k < 40; ++k) {
    const auto a = gear_at(k * dt, w0, alpha, a_c), b = gear_at((k + 1) * dt, w0, alpha, a_c);
    const coupling::DamperLoad l = d->advance(a, b);
    const double th = 0.5 * (a.angle_rad + b.angle_rad), w = 0.5 * (a.speed_rad_per_s + b.speed_rad_per_s);
    const double cx = std::cos(th) * s.mx - std::sin(th) * s.my, cy = std::sin(th) * s.mx + std::cos(th) * s.my;
    const Eigen::Vector2d ga(-a_c.x(), -g - a_c.y());  // g - a_c
    // no Euler terms in the loop (above), whatever the gear's angular acceleration
    const Eigen::Vector2d f = s.mass * ga + w * w * Eigen::Vector2d(cx, cy);
    const double torque = cx * ga.y() - cy * ga.x();
    const double scale = s.mass * (w * w * kRc + std::abs(g) + a_c.norm()) + 1e-30;
    EXPECT_NEAR(l.force_n.x(), f.x(), 1e-11 * scale) << "interval " << k;
    EXPECT_NEAR(l.force_n.y(), f.y(), 1e-11 * scale) << "interval " << k;
    EXPECT_NEAR(l.torque_n_m, torque, 1e-11 * scale * kRc) << "interval " << k;
    EXPECT_NEAR(l.axial_tilt.x(), 0.0, 1e-11 * scale) << "no axial load";
  }
  // No contact works: nothing dissipates; the bed's inertial kinetic energy is the rigid body's.
  EXPECT_EQ(d->dissipated_j(), e0);
  const auto end = gear_at(40 * dt, w0, alpha, Eigen::Vector2d::Zero());
  const auto e = d->energy_state(end);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->frame_kinetic_j, 0.0);
  EXPECT_NEAR(e->inertial_kinetic_j, 0.5 * s.inertia * end.speed_rad_per_s * end.speed_rad_per_s,
              1e-12 * s.inertia * end.speed_rad_per_s * end.speed_rad_per_s);
}

}  // namespace

TEST(FrozenBed, on_a_steadily_turning_gear_it_pulls_with_its_weight_and_its_centrifugal_force) {
  expect_rigid_body_load(9.81, 10 * pi, 0.0, Eigen::Vector2d::Zero());
}

TEST(FrozenBed, on_an_accelerating_gear_the_loop_adds_its_mass_and_leaves_its_inertia_out) {
  // w' = 500 rad/s^2 and a_c = (30, -20) m/s^2: the Euler and d'Alembert terms are of the
  // size of the weight and the centrifugal force, so dropping the one or keeping the other fails.
  expect_rigid_body_load(9.81, 10 * pi, 500.0, Eigen::Vector2d(30, -20));
}

TEST(FrozenBed, its_load_carries_the_euler_terms_of_its_moment_of_inertia) {
  // FrozenBed::load in the frame's axes at angle theta: F = M R(-theta)(g - a_o) + M w^2 r_cm
  // + w' M (y_cm, -x_cm), T_z = (r_cm x M R(-theta)(g - a_o))_z - w' J.
  auto d = tube_with_spheres(9.81);
  const coupling::FrozenBed fb(d->engine());
  const Sums s = bed_sums();
  const double th = 0.7, w = 10 * pi, wd = 500;
  const dem::Vec3 ao(30, -20, 0);
  dem::WallLoads out;
  fb.load(th, w, wd, ao, false, out);
  const double c = std::cos(th), sn = std::sin(th);
  const double gx = -ao.x(), gy = -9.81 - ao.y();  // g - a_o, inertial
  const double ax = c * gx + sn * gy, ay = -sn * gx + c * gy;  // R(-theta)(g - a_o)
  const double fx = s.mass * ax + w * w * s.mx + wd * s.my, fy = s.mass * ay + w * w * s.my - wd * s.mx;
  const double tz = s.mx * ay - s.my * ax - wd * s.inertia;  // (r_cm x M a)_z with M r_cm = (mx, my)
  const double scale = s.mass * (w * w * kRc + 9.81 + 36.1 + wd * kRc);
  EXPECT_NEAR(out.total_force_n.x(), fx, 1e-12 * scale);
  EXPECT_NEAR(out.total_force_n.y(), fy, 1e-12 * scale);
  EXPECT_NEAR(out.total_moment_nm.z(), tz, 1e-12 * scale * kRc);
}

TEST(FrozenBed, each_particle_loads_the_wall_it_presses_on) {
  // Without gravity the load of each glued sphere is its centrifugal force, radial from the
  // gear axis, at every angle: the ray from the sphere along it meets the tube's far side,
  // at distance R cos(pi/96) .. R from the cavity axis (a facet's chord), and the
  // triangles' forces and moments (about their centroids, at the hit points) must add up to
  // the bed's total force and moment about the gear axis to round-off (each hit point lies
  // on its sphere's line of force).
  auto d = tube_with_spheres(0.0);
  d->keep_triangle_loads(true);
  d->freeze_bed();
  const auto& fb = *d->frozen_bed();
  const auto& walls = d->engine().walls();
  const double dt = 4 * d->engine().dt_s();
  for (int k = 0; k < 5; ++k) {
    const int t = fb.carrier_triangle()[k];
    ASSERT_GE(t, 0);
    const auto& tv = walls.triangles[t];
    const dem::Vec3 c = (walls.vertices_m[tv[0]] + walls.vertices_m[tv[1]] + walls.vertices_m[tv[2]]) / 3.0;
    // outward from the gear axis, beyond the sphere (the engine's order: it sorts by cell)
    const dem::Vec3& x = d->engine().position(k);
    const double rho_sphere = std::hypot(x.x(), x.y()), rho_c = std::hypot(c.x(), c.y());
    EXPECT_GT(rho_c, rho_sphere) << "sphere " << k;
    const double from_axis = std::hypot(c.x() - kRc, c.y());
    EXPECT_GT(from_axis, kR * std::cos(pi / 96) - 1e-9) << "sphere " << k;
    EXPECT_LT(from_axis, kR + 1e-9) << "sphere " << k;
  }
  const auto a = gear_at(0, 10 * pi, 0, Eigen::Vector2d::Zero()), b = gear_at(dt, 10 * pi, 0, Eigen::Vector2d::Zero());
  d->advance(a, b);
  dem::Vec3 f = dem::Vec3::Zero(), m = dem::Vec3::Zero();
  for (std::size_t t = 0; t < walls.triangles.size(); ++t) {
    const auto& tv = walls.triangles[t];
    const dem::Vec3 c = (walls.vertices_m[tv[0]] + walls.vertices_m[tv[1]] + walls.vertices_m[tv[2]]) / 3.0;
    f += d->mean_triangle_force_n()[t];
    m += c.cross(d->mean_triangle_force_n()[t]) + d->mean_triangle_moment_nm()[t];
  }
  const Sums s = bed_sums();
  const double w = 10 * pi, ref = s.mass * w * w * kRc;
  // frame axes: F = w^2 (sum m x, sum m y), no moment about z (radial forces), but the axial
  // offsets z_i give tilting moments (z_i e_z x F_i), which the triangles must carry too.
  EXPECT_NEAR(f.x(), w * w * s.mx, 1e-12 * ref);
  EXPECT_NEAR(f.y(), w * w * s.my, 1e-12 * ref);
  dem::Vec3 moment = dem::Vec3::Zero();
  for (const auto& p : kPlaces) moment += dem::Vec3(p[0], p[1], p[2]).cross(dem::Vec3(kMass * w * w * p[0], kMass * w * w * p[1], 0));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m[i], moment[i], 1e-11 * ref * kRc) << "moment axis " << i;
}
