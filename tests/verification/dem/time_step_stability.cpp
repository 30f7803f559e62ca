// The stability limit of the DEM's step for a preloaded, damped Hertz contact (the
// question behind issue 22 item 3: is 0.2 T_R too coarse for a bed pinned by the field?).
//
// Closed form. The engine is leapfrog (velocity Verlet with fused kicks, integrator.cpp):
// v_{n+1/2} = v_{n-1/2} + dt F(x_n, v_{n-1/2}) / m, x_{n+1} = x_n + dt v_{n+1/2}; the
// dashpot sees the half-step velocity. A contact linearised about its static overlap d0
// (stiffness S_n = dF/dd = 2 E* sqrt(R* d0), damping c_n = 2 sqrt(5/6) |beta| sqrt(S_n m*),
// Tsuji et al. 1992) is then x_{n+1} = (2 - a - b) x_n - (1 - b) x_{n-1} with
// a = (w0 dt)^2, w0 = sqrt(S_n / m*), b = 2 zeta w0 dt, zeta = sqrt(5/6) |beta|
// (beta = ln e / sqrt(ln^2 e + pi^2)). Its roots lie inside the unit circle iff (Jury)
// 0 < b < 2 and a + 2 b < 4, i.e.
//     w0 dt < 2 (sqrt(1 + zeta^2) - zeta)        (1.645 at e = 0.5, the paper rig's)
// and just above it one root is real and below -1: the overlap flips about d0 every step
// and grows. Spectral radius at 0.95 of the limit 0.62 per step, at 1.05 1.44 (e = 0.5):
// over 30 steps a perturbation shrinks by 6e-7 or grows by 5.6e4. The test puts one
// tungsten sphere on an aluminium wall at real stiffness, pressed by a body force, starts
// it 1e-6 d0 off its static overlap and steps 30 times at both steps: below the limit
// it must have decayed (factor < 1e-3), above it grown (> 1e3). A limit more than about 5 %
// off either way fails one of the two (the undamped limit 2 puts the step "below" at
// w0 dt = 1.9, and there the perturbation grew x 5.8e7).
//
// What it says about 0.2 T_R: w0 grows only as F0^(1/6). For 2 mm tungsten spheres at real
// stiffness, w0 dt at 0.2 T_R (2.65e-7 s) is 0.05 on the aluminium wall and 0.09 between two
// spheres at 1 N of preload, 0.07 / 0.13 at 10 N: 12 to 30 times below the limit, which
// needs some 1e9 N (wall) or 4e7 N (pair). So this limit is not what makes the paper
// slice's book exceed its energy at 0.2 T_R (docs/dem-config.md, "The time step at real
// stiffness").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "tests/verification/dem/dem_setup.hpp"

namespace pdrig::test::dem {
namespace {

constexpr double kRadius = 1e-3, kRestitution = 0.5, kField = 1000;  // m, 1, m/s^2

double zeta() {
  const double lb = std::log(kRestitution);
  return std::sqrt(5.0 / 6.0) * std::abs(lb / std::sqrt(lb * lb + std::numbers::pi * std::numbers::pi));
}
double limit() { return 2 * (std::sqrt(1 + zeta() * zeta()) - zeta()); }

struct Perturbed {
  double growth;  // |d - d0| after the steps over |d - d0| at the start
};

// One sphere on the wall z = 0 under the body force m g (-z), at w0 dt = `w0_dt`.
Perturbed perturbed_contact(double w0_dt, int steps) {
  const Material w = tungsten(), al = aluminium();
  const double m = w.density_kg_per_m3 * 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3);
  const double e_star = 1.0 / ((1 - w.poisson_ratio * w.poisson_ratio) / w.youngs_modulus_pa +
                               (1 - al.poisson_ratio * al.poisson_ratio) / al.youngs_modulus_pa);
  const double f0 = m * kField;
  const double d0 = std::pow(3 * f0 / (4 * e_star * std::sqrt(kRadius)), 2.0 / 3.0);  // F = 4/3 E* sqrt(R) d^1.5
  const double w0 = std::sqrt(2 * e_star * std::sqrt(kRadius * d0) / m);              // wall: R* = R, m* = m
  EngineOptions opt;
  opt.dt_s = w0_dt / w0;
  opt.skin_m = 0.2 * kRadius;
  opt.gravity_m_per_s2 = Vec3(0, 0, -kField);
  Engine eng(rig_materials(kRestitution, 0.0, 0.0), law("hertz_mindlin"), opt);
  const double start = 1e-6 * d0;
  eng.add_particle({Vec3(0.004, -0.004, kRadius - d0 - start), Vec3::Zero(), Vec3::Zero(), kRadius, 0});
  eng.set_walls(flat_wall(0.01), 1);
  eng.set_frame(FrameMotion{});  // inertial; sets the body force before the first evaluation
  for (int s = 0; s < steps; ++s) eng.step();
  const double d = kRadius - eng.position(eng.index_of(0)).z();
  return {std::abs(d - d0) / start};
}

TEST(DemTimeStep, a_preloaded_damped_hertz_contact_is_stable_below_the_leapfrog_limit_and_not_above) {
  std::printf("zeta %.5f, limit w0 dt %.5f\n", zeta(), limit());
  const Perturbed below = perturbed_contact(0.95 * limit(), 30), above = perturbed_contact(1.05 * limit(), 30);
  std::printf("30 steps at 0.95 / 1.05 of the limit: perturbation x %.3g / x %.3g\n", below.growth, above.growth);
  EXPECT_LT(below.growth, 1e-3);
  EXPECT_GT(above.growth, 1e3);
}

}  // namespace
}  // namespace pdrig::test::dem
