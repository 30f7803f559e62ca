// The coupled run's closed energy balance of the particles (CoupledResult::energy,
// coupled_simulation.hpp), checked two ways:
//  1. The state terms against their closed forms: a bed at rest in a frame turning at omega
//     (angle theta about z), the gear centre at X moving at V, has the inertial kinetic
//     energy sum 1/2 m |V + omega z x r|^2 + 1/2 (2/5 m R^2) omega^2
//       = 1/2 M |V|^2 + omega V . (z x sum m r) + 1/2 omega^2 sum m rho^2 + 1/5 omega^2 sum m R^2
//     (r in inertial axes, rho its distance from the axis) and the gravity potential
//     -M g . (X + R(theta) r_cm), all times the load scale; masses from the density here.
//     Round-off (1e-12 relative).
//  2. A coupled run (the quick case's gear pair and damper, 600 rpm, 20 %, the bed falling
//     from its fill lattice onto the wall, 0.02 s recorded from t = 0; rolling resistance off)
//     at DEM steps 0.2 and 0.1 T_R: the inertial balance (walls' work + gravity's =
//     dissipated + kinetic change + elastic change) and the gear-fixed frame's (body forces'
//     work = ...) each leave a residual of first order in the step (the engine's books take
//     the half-step velocities): it halves with the step (ratio 1.5-2.6) and its
//     extrapolation to dt -> 0, 2 r(dt/2) - r(dt), is within 1 % of the dissipated energy
//     (the criterion). Both runs start from one state (no warm-up), so they differ
//     by the step alone until the bed's chaos separates them. Until session 12 the record
//     began after 0.2 revolution of warm-up at each step, so the two records began from two
//     different beds, and the ratio measured the beds as much as the step: it passed at that
//     warm-up and failed at 0.22 and 0.25 revolution, before the DEM's wrap and concave-edge
//     fixes as after them (ratios 1.37-4.8). From t = 0: residuals -3.66 / -1.63 % of the
//     dissipated (inertial), -3.71 / -1.67 % (frame), with the fixes or without, at 0.01, 0.02,
//     0.03 and 0.04 s. The coupling's excess (what the particles got that the gear did not
//     give: the load lags one interval, and the interval is 5 steps) shrinks too (ratio > 1.5;
//     1.9 here, and it holds at 0.01 s, while past 0.02 s the separated beds' chaos dominates
//     this small term).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "config/params.hpp"
#include "sim/coupling/coupled_simulation.hpp"
#include "sim/coupling/dem_damper.hpp"
#include "sim/gear/gear_case.hpp"

using namespace pdrig::sim;

namespace {

const std::filesystem::path kQuick = std::filesystem::path(PDRIG_SOURCE_DIR) / "config/sim/quick.json";

nlohmann::json quick() { return pdrig::config::load_json_file(kQuick); }

coupling::DemDamperSetup damper_of(const nlohmann::json& j, nlohmann::json damper, double rpm, double fill, double fs) {
  return coupling::make_dem_damper(damper, "quick.json", kQuick.parent_path(), rpm, fill, 1 / fs,
                                   j["coupling"]["dem_steps_per_interval"].get<int>(),
                                   j["coupling"]["cavity_length_m"].get<double>());
}

}  // namespace

TEST(CoupledEnergyBalance, a_bed_at_rest_in_the_turning_frame_has_the_closed_form_kinetic_and_gravity_energies) {
  const nlohmann::json j = quick();
  const double rpm = 600, omega = rpm * 2 * std::numbers::pi / 60, theta = 0.7;
  auto setup = damper_of(j, j["damper"], rpm, 0.1, 6400);
  dem::Engine& eng = setup.damper->engine();
  dem::FrameMotion f = eng.frame();
  f.prescribed = true;
  f.angle_rad = theta;
  f.since_s = eng.time_s();
  eng.set_frame(f);
  coupling::GearMotion now;
  now.centre_m = {1.5e-3, -2e-3};
  now.centre_velocity_m_per_s = {0.3, -0.2};
  const auto e = setup.damper->energy_state(now);
  ASSERT_TRUE(e.has_value());

  const double rho = j["damper"]["materials"][0]["density_kg_per_m3"].get<double>();
  const Eigen::Vector3d g(0, -9.81, 0);  // quick.json's gravity_m_per_s2
  const double c = std::cos(theta), s = std::sin(theta);
  double mass = 0, m_rho2 = 0, m_r2 = 0;
  Eigen::Vector2d m_r = Eigen::Vector2d::Zero();  // inertial axes
  for (std::size_t i = 0; i < eng.size(); ++i) {
    const double R = eng.radius(i), m = rho * 4.0 / 3.0 * std::numbers::pi * R * R * R;
    const dem::Vec3& x = eng.position(i);  // frame axes, from the gear axis
    const Eigen::Vector2d r(c * x.x() - s * x.y(), s * x.x() + c * x.y());
    mass += m;
    m_r += m * r;
    m_rho2 += m * r.squaredNorm();
    m_r2 += m * R * R;
  }
  const Eigen::Vector2d v = now.centre_velocity_m_per_s;
  const double ke = 0.5 * mass * v.squaredNorm() + omega * v.dot(Eigen::Vector2d(-m_r.y(), m_r.x())) +
                    0.5 * omega * omega * m_rho2 + 0.2 * omega * omega * m_r2;
  const double ug = -g.head<2>().dot(mass * now.centre_m + m_r);
  const double L = setup.load_scale;
  std::printf("%zu particles, load x %.3g: inertial KE %.9g J (closed form %.9g), gravity %.9g J (%.9g)\n", eng.size(),
              L, e->inertial_kinetic_j, L * ke, e->gravity_potential_j, L * ug);
  EXPECT_NEAR(e->inertial_kinetic_j, L * ke, 1e-12 * L * ke);
  EXPECT_NEAR(e->gravity_potential_j, L * ug, 1e-12 * L * mass * 9.81 * 0.2);  // M g x (0.2 m, the cavity's reach)
  EXPECT_NEAR(e->frame_kinetic_j, 0.0, 1e-300);  // at rest in the frame
}

TEST(CoupledEnergyBalance, a_coupled_run_closes_both_balances_to_first_order_in_the_time_step) {
  const nlohmann::json j = quick();
  const double rpm = 600, fs = 6400;
  auto gp = gear::load_gear_pair(pdrig::config::Params::from_json(j["gear_pair"], "quick.json: gear_pair"), rpm);
  (void)gear::load_housing(pdrig::config::Params::from_json(j["housing"], "quick.json: housing"), gp);
  const gear::GearPairModel model(gp);
  struct Run { coupling::CoupledEnergyBalance e; double work_on_gear_j; double dt_s; };
  auto run = [&](double fraction) {
    nlohmann::json d = j["damper"];
    for (auto& in : d["interactions"]) in["rolling_friction"] = 0.0;
    d["time_step"]["rayleigh_fraction"] = fraction;
    auto setup = damper_of(j, d, rpm, 0.2, fs);
    coupling::CoupledOptions o;
    o.coupling_interval_s = setup.coupling_interval_s;
    o.sample_rate_hz = fs;
    o.warmup_s = 0;  // both steps from one state (top of file)
    o.duration_s = 0.02;
    const auto r = coupling::run_coupled(model, *setup.damper, o);
    EXPECT_TRUE(r.energy.has_value());
    return Run{r.energy.value_or(coupling::CoupledEnergyBalance{}), r.work_on_gear_j, setup.dt_s};
  };
  const Run a = run(0.2), b = run(0.1);
  for (const Run* r : {&a, &b})
    std::printf("dt %.3g s: walls %.5g + gravity %.5g J = dissipated %.5g + kinetic %.5g + elastic %.5g + residual "
                "%.4g (%.2f %%); frame: body %.5g, kinetic %.5g, residual %.4g (%.2f %%); gear gave %.5g, excess %.4g\n",
                r->dt_s, r->e.walls_work_j, r->e.gravity_work_j, r->e.dissipated_j, r->e.inertial_kinetic_change_j,
                r->e.elastic_change_j, r->e.inertial_residual_j, 100 * r->e.inertial_residual_j / r->e.dissipated_j,
                r->e.frame_body_work_j, r->e.frame_kinetic_change_j, r->e.frame_residual_j,
                100 * r->e.frame_residual_j / r->e.dissipated_j, -r->work_on_gear_j, r->e.coupling_excess_j);
  ASSERT_GT(b.e.dissipated_j, 0.1);  // the bed falls onto the wall: tenths of a joule
  for (auto res : {&coupling::CoupledEnergyBalance::inertial_residual_j, &coupling::CoupledEnergyBalance::frame_residual_j}) {
    const double ra = a.e.*res, rb = b.e.*res;
    EXPECT_GT(ra / rb, 1.5);
    EXPECT_LT(ra / rb, 2.6);
    EXPECT_LT(std::abs(2 * rb - ra), 0.01 * b.e.dissipated_j);
  }
  EXPECT_GT(std::abs(a.e.coupling_excess_j) / std::abs(b.e.coupling_excess_j), 1.5);
  // The parts add up and the walls did the work the gear model's velocities give.
  EXPECT_NEAR(b.e.dissipated_normal_j + b.e.dissipated_friction_j + b.e.dissipated_rolling_j, b.e.dissipated_j,
              1e-12 * b.e.dissipated_j);
  EXPECT_EQ(b.e.dissipated_rolling_j, 0.0);
  EXPECT_EQ(b.e.elastic_walls_work_j, 0.0);  // rigid walls
}
