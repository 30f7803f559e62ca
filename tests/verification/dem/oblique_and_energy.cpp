// Chung & Ooi (2011) test 6 (oblique impact of a sphere on a wall), energy conservation
// with e = 1 and no friction, the closing energy balance with every dissipation channel
// active, and the centrifugal equilibrium of a particle on a rotating cylinder wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <sstream>

#include "sim/dem/contact/kernels.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/verification/dem/dem_setup.hpp"

namespace pdrig::test::dem {
namespace {

constexpr double kR = 1e-3;

double mass(double r = kR) { return tungsten().density_kg_per_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

struct Rebound {
  double v_t, omega_y, v_n;
};

Rebound oblique(double v_n, double v_t, double mu, double dt_s) {
  EngineOptions opt;
  opt.dt_s = dt_s;
  opt.skin_m = 0.2 * kR;
  Engine eng(rig_materials(1.0, mu, 0.0), law("hertz_mindlin"), opt);
  eng.add_particle({Vec3(0, 0, kR + 5 * v_n * dt_s), Vec3(v_t, 0, -v_n), Vec3::Zero(), kR, 0});
  eng.set_walls(flat_wall(0.05), 1);
  bool touched = false;
  for (int s = 0; s < 200000; ++s) {
    eng.step();
    const double z = eng.position(0).z();
    if (z < kR) touched = true;
    if (touched && z > kR + 1e-9) break;
  }
  return {eng.velocity(0).x(), eng.omega(0).y(), eng.velocity(0).z()};
}

// Gross sliding (tan(theta) > 3.5 mu (1 + e)): the tangential impulse is mu times the
// normal impulse m (1 + e) v_n, so with e = 1
//   v_t' = v_t - 2 mu v_n,  omega' = 5 mu v_n / R  (I = 2/5 m R^2),
// independent of the elastic constants (Maw, Barber & Fawcett 1976; Chung & Ooi test 6).
// The torque lever is the distance to the contact point, R - d, not R: at v_n = 0.1 m/s
// d_max/R = 7e-4, so the spin carries a relative error below 1e-3; the velocities are
// impulse integrals accurate to O(dt^2) at dt ~ t_c/600. Tolerance 2e-3 of v_n.
TEST(DemObliqueImpact, gross_sliding_rebound_matches_coulomb_impulse) {
  const double v_n = 0.1, mu = 0.3;
  for (double tan_theta : {2.0, 4.0, 8.0}) {
    const Rebound r = oblique(v_n, tan_theta * v_n, mu, 3e-9);
    EXPECT_NEAR(r.v_n, v_n, 2e-3 * v_n);
    EXPECT_NEAR(r.v_t, tan_theta * v_n - 2 * mu * v_n, 2e-3 * v_n) << "tan theta " << tan_theta;
    // Rolling sense about +y for motion along +x on a floor below: omega_y > 0.
    EXPECT_NEAR(r.omega_y * kR, 5 * mu * v_n, 2e-3 * v_n) << "tan theta " << tan_theta;
  }
}

// Tangential restitution of the contact point e_t = v_tc'/v_tc against incidence:
// - small incidence, full stick: no closed form (Mindlin stiffness varies with d); oracle
//   is scipy integrating the 2-DOF stick equations (mindlin_stick_oracle.py). Tolerance
//   5e-3: lever R - d (7e-4 R) and O(dt^2) of the integrator.
// - gross sliding: e_t = 1 - 3.5 mu (1 + e)/tan(theta) exactly (tolerance 2e-3/tan).
// The rebound angle of the contact point grows with incidence in the sliding regime.
TEST(DemObliqueImpact, tangential_restitution_follows_stick_oracle_and_coulomb_limit) {
  const double v_n = 0.1, mu = 0.3;
  const double e_star = effective_youngs_modulus_pa(3.24e11, 0.28, 7.1e10, 0.33);
  const double g_star = effective_shear_modulus_pa(3.24e11, 0.28, 7.1e10, 0.33);
  char args[256];
  std::snprintf(args, sizeof args, " %.17g %.17g %.17g %.17g %.17g 0.02 0.05 0.1", e_star, g_star, mass(), kR, v_n);
  const std::string out = run_command(std::string(PDRIG_PYTHON) + " " + PDRIG_SOURCE_DIR +
                                      "/tests/verification/dem/mindlin_stick_oracle.py" + args);
  std::istringstream in(out);
  std::printf("tan(theta)  e_t dem   e_t reference\n");
  double last_angle = -10;
  for (double tan_theta : {0.02, 0.05, 0.1, 2.0, 4.0}) {
    const Rebound r = oblique(v_n, tan_theta * v_n, tan_theta < 1 ? 10.0 : mu, 6e-9);
    const double v_tc_in = tan_theta * v_n;
    const double v_tc_out = r.v_t - r.omega_y * kR;  // contact point at -R z: v + w x (-R z)
    const double e_t = v_tc_out / v_tc_in;
    double ref = 0;
    if (tan_theta < 1) {
      double tt = 0;
      ASSERT_TRUE(in >> tt >> ref) << out;
      EXPECT_NEAR(e_t, ref, 5e-3) << "tan theta " << tan_theta;
    } else {
      ref = 1.0 - 3.5 * mu * 2.0 / tan_theta;
      EXPECT_NEAR(e_t, ref, 2e-3 / tan_theta) << "tan theta " << tan_theta;
      const double angle = std::atan2(v_tc_out, r.v_n);
      EXPECT_GT(angle, last_angle);
      last_angle = angle;
    }
    std::printf("%6.2f  %9.5f  %9.5f\n", tan_theta, e_t, ref);
  }
}

// Chung & Ooi test 7 (impact of a spinning sphere on a wall, no translation along it),
// gross sliding throughout (|w R| >> v_n): with e = 1 the friction impulse 2 mu m v_n gives
//   v_t' = 2 mu v_n,  w' = w0 - 5 mu v_n / R.  Tolerance as for the oblique case (2e-3).
TEST(DemObliqueImpact, spinning_sphere_rebound_matches_coulomb_impulse) {
  const double v_n = 0.1, mu = 0.3, w0 = 2000.0;  // w0 R = 2 m/s >> v_n
  EngineOptions opt;
  opt.dt_s = 6e-9;
  opt.skin_m = 0.2 * kR;
  Engine eng(rig_materials(1.0, mu, 0.0), law("hertz_mindlin"), opt);
  eng.add_particle({Vec3(0, 0, kR + 5 * v_n * opt.dt_s), Vec3(0, 0, -v_n), Vec3(0, w0, 0), kR, 0});
  eng.set_walls(flat_wall(0.05), 1);
  bool touched = false;
  for (int s = 0; s < 200000; ++s) {
    eng.step();
    if (eng.position(0).z() < kR) touched = true;
    if (touched && eng.position(0).z() > kR + 1e-9) break;
  }
  EXPECT_NEAR(eng.velocity(0).x(), 2 * mu * v_n, 2e-3 * v_n);
  EXPECT_NEAR(eng.omega(0).y() * kR, w0 * kR - 5 * mu * v_n, 2e-3 * v_n);
  EXPECT_NEAR(eng.velocity(0).z(), v_n, 2e-3 * v_n);
}

// Chung & Ooi test 3 for unequal spheres (R 1 mm and 2 mm, same material), elastic:
// Hertz contact time with R* = R1 R2/(R1+R2), m* = m1 m2/(m1+m2), and the rebound of the
// 1-D elastic collision v1' = ((m1-m2) v1 + 2 m2 v2)/(m1+m2). Tolerance 1e-4 as for the
// equal spheres (dt = t_c/1300).
TEST(DemNormalImpactUnequal, unequal_spheres_follow_hertz_and_momentum_exchange) {
  const double r1 = 1e-3, r2 = 2e-3, v = 1.0;
  const double m1 = mass(r1), m2 = mass(r2);
  const double e_star = effective_youngs_modulus_pa(3.24e11, 0.28, 3.24e11, 0.28);
  const double r_star = r1 * r2 / (r1 + r2), m_star = m1 * m2 / (m1 + m2);
  const double d_max = hertz_max_overlap_m(e_star, r_star, m_star, v);
  const double t_c = 0.8 * std::beta(0.4, 0.5) * d_max / v;
  EngineOptions opt;
  opt.dt_s = t_c / 1300;
  opt.skin_m = 0.2e-3;
  Engine eng(rig_materials(1.0, 0.0, 0.0), law("hertz_mindlin"), opt);
  const double gap = 10.3 * v * opt.dt_s;
  eng.add_particle({Vec3(-r1 - gap / 2, 0, 0), Vec3(v / 2, 0, 0), Vec3::Zero(), r1, 0});
  eng.add_particle({Vec3(r2 + gap / 2, 0, 0), Vec3(-v / 2, 0, 0), Vec3::Zero(), r2, 0});
  double prev = -1, t0 = -1, t1 = -1, dmax = 0;
  for (int s = 0; s < 100000 && t1 < 0; ++s) {
    eng.step();
    const double d = r1 + r2 - (eng.position(eng.index_of(1)) - eng.position(eng.index_of(0))).norm();
    if (prev <= 0 && d > 0) t0 = eng.time_s() - opt.dt_s * d / (d - prev);
    if (prev > 0 && d <= 0) t1 = eng.time_s() - opt.dt_s * d / (d - prev);
    dmax = std::max(dmax, d);
    prev = d;
  }
  EXPECT_NEAR((t1 - t0) / t_c, 1.0, 1e-4);
  EXPECT_NEAR(dmax / d_max, 1.0, 1e-4);
  const double v1 = ((m1 - m2) * (v / 2) + 2 * m2 * (-v / 2)) / (m1 + m2);
  const double v2 = ((m2 - m1) * (-v / 2) + 2 * m1 * (v / 2)) / (m1 + m2);
  EXPECT_NEAR(eng.velocity(eng.index_of(0)).x(), v1, 1e-4 * v);
  EXPECT_NEAR(eng.velocity(eng.index_of(1)).x(), v2, 1e-4 * v);
}

// A gas of spheres in a closed cylinder, e = 1, mu = 0, no gravity: KE + elastic energy is
// conserved by the symplectic integrator up to O(dt^2) fluctuations. Tolerance: 2e-4 of
// the initial energy at dt = 0.1 T_R, and the error must drop >= 2.5x when dt is halved
// (second order would give 4x; 2.5 leaves room for the non-smooth contact onset).
double gas_energy_error(double dt_fraction) {
  EngineOptions opt;
  opt.skin_m = 0.2 * kR;
  opt.dt_s = 1;  // replaced below
  MaterialTable mats = rig_materials(1.0, 0.0, 0.0);
  const double tr = rayleigh_time_s(kR, mats.scaled_youngs_modulus_pa(0), 0.28, 19350.0);
  opt.dt_s = dt_fraction * tr;
  Engine eng(std::move(mats), law("hertz_mindlin"), opt);
  eng.set_walls(make_capped_cylinder(0.006, 0.012, Vec3(0, 0, 0), 24, 4), 1);
  std::mt19937 rng(7);
  std::normal_distribution<double> nv(0.0, 1.0);
  for (int ix = 0; ix < 4; ++ix)
    for (int iy = 0; iy < 4; ++iy)
      for (int iz = 0; iz < 5; ++iz)
        eng.add_particle({Vec3(-0.0033 + 0.0022 * ix, -0.0033 + 0.0022 * iy, 0.0015 + 0.0022 * iz),
                          Vec3(nv(rng), nv(rng), nv(rng)), Vec3::Zero(), kR, 0});
  eng.prepare();  // forces and energies of the initial state
  const double e0 = eng.energies().mechanical_j();
  double worst = 0;
  const long long steps = static_cast<long long>(2e-3 / opt.dt_s);
  for (long long s = 0; s < steps; s += 50) {
    eng.step(50);
    worst = std::max(worst, std::abs(eng.energies().mechanical_j() - e0) / e0);
  }
  EXPECT_GT(eng.stats().list_builds, 2);
  return worst;
}

TEST(DemEnergy, elastic_frictionless_gas_conserves_energy_with_second_order_error) {
  const double e1 = gas_energy_error(0.2), e2 = gas_energy_error(0.1);
  std::printf("max |dE|/E0: dt = 0.2 T_R %.3e, 0.1 T_R %.3e (ratio %.2f)\n", e1, e2, e1 / e2);
  EXPECT_LT(e2, 2e-4);
  EXPECT_GT(e1 / e2, 2.5);
}

// A sphere sliding without friction or damping (e = 1, mu = 0) across the concave edge
// of a V-groove (two planes at 180 - 5.625 degrees, the angle between neighbouring facets
// of a 64-sided cylinder, the cavity's faceting), pressed by a 1100 m/s^2 field (the
// centrifugal field at 1000 rpm and 0.1 m): nothing dissipates, so the book's residual
// KE + elastic - initial - body work must stay at the integrator's error, which is second
// order and bounded (DemEnergy.elastic_frictionless_gas_*). Before the concave-edge rule
// (wall_contacts.cpp, drop_repeated_hits) the contact with the plane being left vanished
// with its full overlap as the centre crossed the edge's normal plane and reappeared on the
// way back: a jump of the order of the Hertz energy at the static overlap,
// E_H = (8/15) E* sqrt(R) d^(5/2), at each crossing (measured 0.50 E_H at 0.1 T_R and 0.54 E_H
// at 0.2 T_R; with the rule 7e-4 and 3e-3 E_H). Bound: 1 % of E_H.
double concave_edge_residual_over_hertz_energy(double dt_fraction) {
  const double g = 1100, theta = std::numbers::pi / 32, half = 0.01, len = 0.01;
  MaterialTable mats = rig_materials(1.0, 0.0, 0.0, 1e-3);
  EngineOptions opt;
  opt.skin_m = 0.2 * kR;
  opt.gravity_m_per_s2 = Vec3(0, 0, -g);
  opt.dt_s = dt_fraction * rayleigh_time_s(kR, mats.scaled_youngs_modulus_pa(0), 0.28, 19350.0);
  const double e_t = mats.scaled_youngs_modulus_pa(0), e_a = mats.scaled_youngs_modulus_pa(1);
  const double e_star = 1.0 / ((1 - 0.28 * 0.28) / e_t + (1 - 0.33 * 0.33) / e_a);
  Engine eng(std::move(mats), law("hertz_mindlin"), opt);
  // A: z = 0 for x in [0, len]; B: rising towards -x, z = -x tan(theta).
  WallMesh m;
  m.vertices_m = {Vec3(0, -half, 0), Vec3(len, -half, 0), Vec3(len, half, 0), Vec3(0, half, 0),
                  Vec3(-len, -half, len * std::tan(theta)), Vec3(-len, half, len * std::tan(theta))};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 0, 3}, {4, 3, 5}};
  m.element_ids = {0, 1, 2, 3};
  eng.set_walls(m, 1);
  const double f = mass() * g;
  const double d = std::pow(f / (4.0 / 3.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);  // static overlap
  const double e_h = 8.0 / 15.0 * e_star * std::sqrt(kR) * std::pow(d, 2.5);
  // At rest on A at its static overlap, 2 mm from the edge, sliding towards it at 0.5 m/s:
  // it climbs B by v^2 / 2g = 0.11 mm, about 1.2 mm up the slope, and slides back across.
  eng.add_particle({Vec3(0.002, 0, kR - d), Vec3(-0.5, 0, 0), Vec3::Zero(), kR, 0});
  double worst = 0;
  int crossings = 0;
  bool on_b = false;
  const long long n = static_cast<long long>(0.02 / opt.dt_s);
  for (long long k = 0; k < n; ++k) {
    eng.step();
    worst = std::max(worst, std::abs(eng.energy_balance_residual_j()));
    if ((eng.position(0).x() < 0) != on_b) on_b = !on_b, ++crossings;
  }
  EXPECT_GE(crossings, 2);  // over the edge and back
  std::printf("dt %.2f T_R: static overlap %.3g um, E_H %.3g J, %d crossings, max |residual| %.3g J = %.3g E_H\n",
              dt_fraction, 1e6 * d, e_h, crossings, worst, worst / e_h);
  return worst / e_h;
}

TEST(DemEnergy, a_sphere_sliding_across_a_concave_edge_conserves_energy) {
  EXPECT_LT(concave_edge_residual_over_hertz_energy(0.1), 0.01);
  EXPECT_LT(concave_edge_residual_over_hertz_energy(0.2), 0.01);
}

// A sphere pressed on the wall of a periodic slice (a flat wall along the periodic axis in
// two strips, as the slice's cavity has axial divisions), sliding along the axis across
// the slice's end without friction or damping. Before the fix (a list build whenever a
// particle wraps, engine.hpp moved_beyond_skin) it kept the wall candidates of its old
// image at the other end: it lost the wall for the steps until it had moved half the skin,
// sank into it under the field and met it deep at the next build (the 35 W burst of the
// paper slice at real stiffness, docs/dem-config.md). Now it must touch the wall at every
// step and the book's residual stay at the integrator's error: 1 % of E_H, as above.
TEST(DemEnergy, a_sphere_on_the_wall_of_a_periodic_slice_keeps_it_across_the_slice_end) {
  const double g = 1100, len = 0.0058, half = 0.01;
  MaterialTable mats = rig_materials(1.0, 0.0, 0.0, 1e-3);
  EngineOptions opt;
  opt.skin_m = 0.4 * kR;
  opt.gravity_m_per_s2 = Vec3(0, -g, 0);
  opt.dt_s = 0.2 * rayleigh_time_s(kR, mats.scaled_youngs_modulus_pa(0), 0.28, 19350.0);
  opt.periodic_z = true;
  opt.z_lo_m = 0;
  opt.z_hi_m = len;
  const double e_t = mats.scaled_youngs_modulus_pa(0), e_a = mats.scaled_youngs_modulus_pa(1);
  const double e_star = 1.0 / ((1 - 0.28 * 0.28) / e_t + (1 - 0.33 * 0.33) / e_a);
  Engine eng(std::move(mats), law("hertz_mindlin"), opt);
  WallMesh m;  // y = 0, x in [-half, half], z in [0, len] in two strips
  for (int k = 0; k <= 2; ++k) {
    m.vertices_m.emplace_back(-half, 0, 0.5 * len * k);
    m.vertices_m.emplace_back(half, 0, 0.5 * len * k);
  }
  m.triangles = {{0, 1, 3}, {0, 3, 2}, {2, 3, 5}, {2, 5, 4}};
  m.element_ids = {0, 1, 2, 3};
  eng.set_walls(m, 1);
  const double d = std::pow(mass() * g / (4.0 / 3.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
  const double e_h = 8.0 / 15.0 * e_star * std::sqrt(kR) * std::pow(d, 2.5);
  eng.add_particle({Vec3(0, kR - d, len - 0.05e-3), Vec3(0, 0, 0.5), Vec3::Zero(), kR, 0});
  double worst = 0;
  int wraps = 0, steps_off_wall = 0;
  double z_prev = eng.position(0).z();
  const long long n = static_cast<long long>(0.004 / opt.dt_s);  // 2 mm along the axis
  for (long long k = 0; k < n; ++k) {
    eng.step();
    if (eng.position(0).z() < z_prev) ++wraps;
    z_prev = eng.position(0).z();
    if (eng.wall_contacts().empty()) ++steps_off_wall;
    worst = std::max(worst, std::abs(eng.energy_balance_residual_j()));
  }
  std::printf("%d wrap(s), %d step(s) off the wall of %lld, max |residual| %.3g J = %.3g E_H\n", wraps, steps_off_wall, n,
              worst, worst / e_h);
  EXPECT_EQ(wraps, 1);
  EXPECT_EQ(steps_off_wall, 0);
  EXPECT_LT(worst, 0.01 * e_h);
}

// Every channel on: Hertz-Mindlin with e = 0.5, mu = 0.3, rolling friction 0.01, gravity,
// a wall mesh turning at 600 rpm in the inertial frame and vibrating. The balance
// KE + elastic - initial = wall work + body work - dissipated must close. Each term is
// integrated with the half-step velocity, so the residual is O(dt) of the energy turned
// over (the dashpot and slip losses use v(t + dt/2), the kinetic energy v(t + dt)).
// Tolerance: 4 % of the dissipated energy at dt = 0.2 T_R (the step of production runs)
// and 2 % at 0.1 T_R, and halving dt must at least nearly halve it (ratio > 1.7, order 1).
double balance_residual(double dt_fraction, double* turnover) {
  MaterialTable mats = rig_materials(0.5, 0.3, 0.01, 0.01);
  EngineOptions opt;
  opt.skin_m = 0.2 * kR;
  opt.gravity_m_per_s2 = Vec3(0, -9.81, 0);
  opt.dt_s = dt_fraction * rayleigh_time_s(kR, mats.scaled_youngs_modulus_pa(0), 0.28, 19350.0);
  Engine eng(std::move(mats), law("hertz_mindlin"), opt);
  eng.set_walls(make_capped_cylinder(0.006, 0.008, Vec3(0.0, 0, 0), 24, 4), 1);
  FrameMotion fm;
  fm.kind = FrameKind::inertial;
  fm.speed_rad_per_s = 600 * 2 * std::numbers::pi / 60;
  fm.vibration_amplitude_m = 2e-5;
  fm.vibration_frequency_hz = 300;
  eng.set_frame(fm);
  for (int ix = 0; ix < 4; ++ix)
    for (int iy = 0; iy < 4; ++iy)
      for (int iz = 0; iz < 3; ++iz)
        eng.add_particle({Vec3(-0.0033 + 0.0022 * ix, -0.0033 + 0.0022 * iy, 0.0015 + 0.0025 * iz),
                          Vec3::Zero(), Vec3::Zero(), kR, 0});
  eng.step(static_cast<long long>(0.03 / opt.dt_s));
  const Energies e = eng.energies();
  *turnover = e.dissipated_total_j();
  std::printf("dt %.2f T_R: KE %.3e el %.3e D_n %.3e D_f %.3e D_r %.3e W_wall %.3e W_body %.3e residual %.3e\n",
              dt_fraction, e.kinetic_translational_j + e.kinetic_rotational_j, e.elastic_j, e.dissipated_normal_j,
              e.dissipated_friction_j, e.dissipated_rolling_j, e.wall_work_j, e.body_work_j,
              eng.energy_balance_residual_j());
  EXPECT_GT(e.dissipated_normal_j, 0);
  EXPECT_GT(e.dissipated_friction_j, 0);
  EXPECT_GT(e.dissipated_rolling_j, 0);
  EXPECT_GT(e.wall_work_j, 0);
  return eng.energy_balance_residual_j();
}

TEST(DemEnergy, balance_closes_with_damping_friction_rolling_and_moving_walls) {
  double t1 = 0, t2 = 0;
  const double r1 = balance_residual(0.2, &t1), r2 = balance_residual(0.1, &t2);
  EXPECT_LT(std::abs(r1), 0.04 * t1);
  EXPECT_LT(std::abs(r2), 0.02 * t2);
  EXPECT_GT(std::abs(r1) / std::abs(r2), 1.7);
}

// One particle in a cavity orbiting the gear axis (no gravity). In the co-rotating frame
// it must come to rest on the facet farthest from the gear axis, at the radius where the
// Hertz wall force balances the centrifugal force:
//   r = d + R_c cos(pi/n) - R_p + delta,  4/3 E* sqrt(R_p) delta^1.5 = m w^2 r.
// The same must hold in the inertial frame with the mesh turning (body-frame position).
// Tolerance: 2 % of delta (~0.5 nm), the residual of the damped settling after 20 ms.
double equilibrium_radius(FrameKind kind, double* expected) {
  const int n = 48;
  const double d = 0.10, rc = 0.01, w = 600 * 2 * std::numbers::pi / 60;
  const double phi = std::numbers::pi / n;  // facet 0's mid-normal points at angle phi
  const Vec3 c(d * std::cos(phi), d * std::sin(phi), 0);
  MaterialTable mats = rig_materials(0.3, 0.3, 0.0);
  EngineOptions opt;
  opt.skin_m = 0.2 * kR;
  opt.dt_s = 0.2 * rayleigh_time_s(kR, mats.scaled_youngs_modulus_pa(0), 0.28, 19350.0);
  const double e_star = effective_youngs_modulus_pa(3.24e11, 0.28, 7.1e10, 0.33);
  Engine eng(std::move(mats), law("hertz_mindlin"), opt);
  eng.set_walls(make_capped_cylinder(rc, 0.01, c - Vec3(0, 0, 0.005), n, 2), 1);
  FrameMotion fm;
  fm.kind = kind;
  fm.speed_rad_per_s = w;
  eng.set_frame(fm);
  const Vec3 dir(std::cos(phi), std::sin(phi), 0);
  const Vec3 p0 = (d + rc * std::cos(phi) - kR - 2e-5) * dir;
  const Vec3 v0 = kind == FrameKind::inertial ? Vec3(Vec3(0, 0, w).cross(p0)) : Vec3::Zero();
  eng.add_particle({p0, v0, kind == FrameKind::inertial ? Vec3(0, 0, w) : Vec3::Zero(), kR, 0});
  eng.step(static_cast<long long>(0.02 / opt.dt_s));
  // Position in the mesh body frame (inertial: undo the mesh rotation).
  Vec3 p = eng.position(0);
  if (kind == FrameKind::inertial) {
    const double a = -w * eng.time_s();
    p = Vec3(std::cos(a) * p.x() - std::sin(a) * p.y(), std::sin(a) * p.x() + std::cos(a) * p.y(), p.z());
  }
  double r = d + rc * std::cos(phi) - kR, delta = 0;
  for (int it = 0; it < 20; ++it) {
    delta = std::pow(mass() * w * w * (r + delta) / (4.0 / 3.0 * e_star * std::sqrt(kR)), 2.0 / 3.0);
  }
  *expected = delta;
  const double radial = p.dot(dir);
  // Coriolis deflects it sideways on the way out and friction holds it there; it must stay
  // on facet 0 (half-width R_c sin(pi/n)), where the normal balance above holds.
  EXPECT_LT(std::abs(p.dot(Vec3(-dir.y(), dir.x(), 0))), rc * std::sin(phi));
  return radial - r;  // measured delta
}

TEST(DemRotatingCylinder, particle_rests_where_centrifugal_force_balances_the_wall) {
  for (FrameKind k : {FrameKind::co_rotating, FrameKind::inertial}) {
    double delta = 0;
    const double measured = equilibrium_radius(k, &delta);
    std::printf("%s: overlap %.4e m, expected %.4e m\n", k == FrameKind::inertial ? "inertial" : "co-rotating",
                measured, delta);
    EXPECT_NEAR(measured, delta, 0.02 * delta);
  }
}

}  // namespace
}  // namespace pdrig::test::dem
