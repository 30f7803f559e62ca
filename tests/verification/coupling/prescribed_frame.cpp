// The DEM engine's prescribed co-rotating frame (used by the coupling) against
// kinematics: a free particle moves on a straight line at constant velocity in the
// inertial frame, whatever the frame does. Here the frame turns with constant angular
// acceleration (theta = th0 + w0 t + alpha t^2 / 2) and its origin accelerates at a
// constant a0, so the particle's frame coordinates are x(t) = R(-theta)(X0 + V0 t -
// a0 t^2 / 2). The engine sees this only through the centrifugal, Coriolis, Euler and
// origin-acceleration forces, updated every step at the step's mid time. The engine's
// velocity Verlet evaluates the velocity-dependent Coriolis force with the half-step
// velocity, which makes the scheme first order in dt for this force (measured: the
// error halves with dt). So the checks are: first order (ratio 1.7-2.3 when dt halves),
// and the Richardson extrapolation 2 e(dt/2) - e(dt) of the error vectors vanishes to
// 1e-5 of the path length, i.e. the frame forces themselves are exact and only the
// integrator's first-order term remains (a wrong Euler, Coriolis or origin term would
// leave an O(1) residue).

#include <gtest/gtest.h>

#include <cmath>

#include "tests/verification/dem/dem_setup.hpp"

using namespace pdrig::sim::dem;

namespace {

Vec3 rot(double th, const Vec3& v) {
  return Vec3(std::cos(th) * v.x() - std::sin(th) * v.y(), std::sin(th) * v.x() + std::cos(th) * v.y(), v.z());
}

Vec3 final_error(double dt, double* path) {
  const double w0 = 31.4, alpha = 200.0, th0 = 0.3, T = 0.05;
  const Vec3 a0(3.0, -5.0, 0.0), X0(0.1, 0.02, 0.0), V0(0.4, -0.3, 0.1);
  EngineOptions o;
  o.dt_s = dt;
  o.skin_m = 0.001;
  Engine e(pdrig::test::dem::rig_materials(0.5, 0.3, 0.01), pdrig::test::dem::law("hertz_mindlin"), o);
  // Frame velocity of the particle: R(-th0) V0 - w0 z x x0 (frame at rest at t = 0).
  const Vec3 x0 = rot(-th0, X0);
  const Vec3 v0 = rot(-th0, V0) - Vec3(-w0 * x0.y(), w0 * x0.x(), 0.0);
  e.add_particle({x0, v0, Vec3::Zero(), 0.001, 0});
  const long long n = std::llround(T / dt);
  for (long long k = 0; k < n; ++k) {
    const double t = k * dt, tm = t + 0.5 * dt;
    FrameMotion f;
    f.kind = FrameKind::co_rotating;
    f.prescribed = true;
    f.speed_rad_per_s = w0 + alpha * tm;
    f.angular_acceleration_rad_per_s2 = alpha;
    f.angle_rad = th0 + w0 * t + 0.5 * alpha * t * t;
    f.since_s = e.time_s();
    f.origin_acceleration_m_per_s2 = a0;
    if (k == 0) e.set_frame(f); else e.update_frame(f);
    e.step(1);
  }
  const double th = th0 + w0 * T + 0.5 * alpha * T * T;
  const Vec3 exact = rot(-th, X0 + V0 * T - 0.5 * a0 * T * T);
  *path = (V0 * T).norm();
  return e.position(0) - exact;
}

}  // namespace

TEST(PrescribedFrame, free_particle_follows_the_inertial_straight_line) {
  double path = 0;
  const Vec3 e1 = final_error(2e-5, &path), e2 = final_error(1e-5, &path);
  const double ratio = e1.norm() / e2.norm();
  EXPECT_GT(ratio, 1.7) << e1.norm() << " " << e2.norm();
  EXPECT_LT(ratio, 2.3) << e1.norm() << " " << e2.norm();
  EXPECT_LT((2 * e2 - e1).norm(), 1e-5 * path) << "extrapolated error over a path of " << path << " m";
}
