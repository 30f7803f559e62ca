// The lumped housing of a bearing seat (sim/gear/housing.hpp) and the axial and tilting
// load path to the bearing-cap sensor (GearPairModel, sim/gear/gear_pair_model.hpp).
// Closed forms:
//  - harmonic bearing force F0 sin(w t) in direction d on m u'' + c u' + k u = F: steady
//    acceleration a = |A| F0 sin(w t + arg A), accelerance A(w) = -w^2 / (k - m w^2 + i c w);
//    the same for a tilting moment on J phi'' + c_t phi' + k_t phi = M with (J, c_t, k_t);
//  - static axial force F_z and tilting moment M on the housing: u_z = F_z / k_z,
//    phi = M / k_t, so the sensor point r moves by u + phi x r, read in the sensor's axes.
// Tolerances: the integrator runs at rtol 1e-10; the transient has decayed by
// exp(-zeta w_n t) < 1e-9 before the fit; amplitude and phase are a least-squares fit of
// sin and cos over whole periods (exact for a sinusoid), so 1e-6 relative in magnitude and
// 1e-6 rad in phase leave margin over the integrator's error.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "sim/gear/dormand_prince.hpp"
#include "sim/gear/gear_pair_model.hpp"
#include "tests/verification/gear/gear_test_rig.hpp"
#include "sim/gear/housing.hpp"

using namespace pdrig::sim::gear;

namespace {

LumpedHousing test_housing() {
  LumpedHousing h;
  h.present = true;
  h.mass_kg = 40;
  h.stiffness_n_per_m = {4e9, 3e9, 2e9};
  h.damping_n_s_per_m = {2 * 0.05 * std::sqrt(4e9 * 40), 2 * 0.03 * std::sqrt(3e9 * 40), 2 * 0.08 * std::sqrt(2e9 * 40)};
  h.tilt_inertia_kg_m2 = 0.4;
  h.tilt_stiffness_n_m_per_rad = 4e7;
  h.tilt_damping_n_m_s_per_rad = 2 * 0.05 * std::sqrt(4e7 * 0.4);
  return h;
}

// Steady acceleration of DOF `dof` (0-2 translations, 3-4 tilts) under a unit harmonic
// load at w: returns the complex amplitude (a = Im(X e^{i w t})).
std::complex<double> simulated_accelerance(const LumpedHousing& h, int dof, double w) {
  auto load = [&](double t, Eigen::Vector3d& f, Eigen::Vector2d& m) {
    f.setZero();
    m.setZero();
    const double s = std::sin(w * t);
    if (dof < 3) f[dof] = s; else m[dof - 3] = s;
  };
  DormandPrince dp(
      [&](double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) {
        Eigen::Vector3d f;
        Eigen::Vector2d m;
        load(t, f, m);
        dy.resize(10);
        dy.head(5) = y.tail(5);
        h.accelerations(y.data(), y.data() + 5, f, m, dy.data() + 5);
      },
      {1e-10, 1e-22, 0.02 * 2 * M_PI / w});
  Eigen::VectorXd y = Eigen::VectorXd::Zero(10), dy(10);
  const double period = 2 * M_PI / w;
  const double settle = std::ceil(25.0 / (0.03 * std::sqrt(2e9 / 40)) / period) * period;  // > 20 / (zeta w_n)
  dp.advance(0, settle, y);
  const int per = 64, periods = 10;
  double ss = 0, sc = 0, cc = 0, as = 0, ac = 0, t = settle;
  for (int k = 1; k <= per * periods; ++k) {
    const double t1 = settle + k * period / per;
    dp.advance(t, t1, y);
    t = t1;
    Eigen::Vector3d f;
    Eigen::Vector2d m;
    load(t, f, m);
    double a[5];
    h.accelerations(y.data(), y.data() + 5, f, m, a);
    const double s = std::sin(w * t), c = std::cos(w * t);
    ss += s * s, sc += s * c, cc += c * c, as += a[dof] * s, ac += a[dof] * c;
  }
  // a = p sin + q cos; X = p + i q  (Im(X e^{iwt}) = p sin + q cos).
  const double det = ss * cc - sc * sc;
  const double p = (as * cc - ac * sc) / det, q = (ac * ss - as * sc) / det;
  return {p, q};
}

}  // namespace

TEST(LumpedHousing, harmonic_bearing_force_gives_the_closed_form_accelerance_in_every_direction) {
  const LumpedHousing h = test_housing();
  for (int dof = 0; dof < 5; ++dof) {
    const double m = dof < 3 ? h.mass_kg : h.tilt_inertia_kg_m2;
    const double k = dof < 3 ? h.stiffness_n_per_m[dof] : h.tilt_stiffness_n_m_per_rad;
    const double c = dof < 3 ? h.damping_n_s_per_m[dof] : h.tilt_damping_n_m_s_per_rad;
    const double wn = std::sqrt(k / m);
    for (double r : {0.3, 0.97, 1.0, 2.5}) {  // below, near, at and above resonance
      const double w = r * wn;
      const std::complex<double> exact = -w * w / std::complex<double>(k - m * w * w, c * w);
      const std::complex<double> sim = simulated_accelerance(h, dof, w);
      EXPECT_NEAR(std::abs(sim) / std::abs(exact), 1.0, 1e-6) << "dof " << dof << " w/w_n " << r;
      EXPECT_NEAR(std::arg(sim / exact), 0.0, 1e-6) << "dof " << dof << " w/w_n " << r;
    }
  }
}

// The whole path: a gear pair whose mesh is open (backlash 1 mm, no load, no transmission
// error) carries a constant external axial force and tilting moment on the driver (the
// damper's DamperLoad::axial_tilt) and a misalignment that does nothing without mesh force.
// At rest the driver's housing is deflected by the closed-form static gains, and the
// bearing-cap sensor on it reads that motion in its mounted axes.
TEST(LumpedHousing, tilted_cavity_load_reaches_the_sensor_z_with_the_closed_form_static_gain) {
  GearPairParams p;
  p.geometry = test::paper_pair_geometry();
  p.stiffness = MeshStiffness::constant(1e9);
  p.backlash_half_m = 1e-3;
  p.driver = {72.2, 0.812, 5e8, 2 * 0.03 * std::sqrt(5e8 * 72.2), false};
  p.driven = {650, 65.8, 1e9, 2 * 0.03 * std::sqrt(1e9 * 650), false};
  p.driver_speed_rpm = 300;
  p.motor_stiffness_n_m_per_rad = 2e4;
  p.motor_damping_n_m_s_per_rad = 50;
  p.driver_housing = test_housing();
  p.driven_housing = test_housing();
  p.misalignment_rad = 2e-4;
  p.load_offset_m = 0.005;
  p.sensor.housing = 1;
  p.sensor.position_m = {0.03, 0.08, -0.05};
  p.sensor.axes << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const GearPairModel m(p);
  const Eigen::Vector3d load(-12.0, 3.5, -2.0);  // F_z [N], M_x, M_y [N m]
  DormandPrince dp([&](double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) { m.rhs(t, y, dy, {0, 0}, 0, nullptr, load); },
                   {1e-10, 1e-22, 1e-4});
  Eigen::VectorXd z = m.static_state(), dz(m.state_size());
  // The slowest housing mode (z: 1.13 kHz at 8 % damping) settles within 0.05 s to 1e-9.
  dp.advance(0, 0.05, z);
  m.rhs(0.05, z, dz, {0, 0}, 0, nullptr, load);
  const LumpedHousing& h = p.driver_housing;
  const Eigen::Vector3d u(0, 0, load[0] / h.stiffness_n_per_m[2]);
  const Eigen::Vector3d phi(load[1] / h.tilt_stiffness_n_m_per_rad, load[2] / h.tilt_stiffness_n_m_per_rad, 0);
  const Eigen::Vector3d expected = p.sensor.axes * (u + phi.cross(p.sensor.position_m));
  const Eigen::Vector3d hu(z[h1], z[h1 + 1], z[h1 + 2]), hphi(z[h1 + 3], z[h1 + 4], 0);
  const Eigen::Vector3d got = p.sensor.axes * (hu + hphi.cross(p.sensor.position_m));
  // The sensor's z (= -model z) carries the axial force and both tilts.
  EXPECT_GT(std::abs(expected[2]), 1e-9);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], expected[i], 1e-7 * expected.norm()) << "sensor axis " << i;
  // The bearing passes the load to the housing unchanged.
  const BearingLoads bl = m.bearing_loads(0.05, z, load);
  EXPECT_NEAR(bl.force_n[0][2], load[0], 1e-12);
  EXPECT_NEAR(bl.moment_n_m[0][0], load[1], 1e-12);
  EXPECT_NEAR(bl.moment_n_m[0][1], load[2], 1e-12);
  // At rest the sensor reads no acceleration.
  EXPECT_LT(m.bearing_cap_acceleration(dz).norm(), 1e-6);
}
