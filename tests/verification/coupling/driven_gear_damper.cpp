// The particle damper in the driven gear (case key coupling.damper_gear = "driven",
// GearPairParams::damper_gear = 2) against the rigid-body result for a bed pinned by the
// centrifugal field. The quick case's damper (5.8 mm periodic slice, E/1000) at 30 % fill
// rides in the driven gear at 1500 rpm of the driver (500 rpm = 52.4 rad/s of the driven
// gear, which turns the other way: clockwise about +z), no gravity. Once the bed has settled
// against the outer wall it turns with the gear as a rigid body of mass M (particles x load
// scale) whose mass centre sits at r_c in the gear frame, so the particles' load on the gear,
// in inertial axes, is F(t) = M omega_2^2 R(theta_2(t)) r_c - M a_centre(t) with theta_2 =
// -(omega_2 t + th2): the centrifugal reaction, rotating with the driven gear at its speed,
// plus the gear centre's vibration (at the mesh frequency and above, which averages out over
// the record). Checks, and why the tolerances:
//  - the direction of F turns at -omega_2 (least-squares slope of the unwrapped angle,
//    1 %: the bed's slow compaction and the vibration move the angle by milliradians; a
//    frame at the driver's speed or in the driver's sense is off by 200 %);
//  - its mean magnitude is M omega_2^2 |r_c| (3 %: r_c is taken at the end of the record,
//    the bed compacts by a fraction of a particle radius during it) and its angle to the
//    driven gear's angle is that of r_c (0.03 rad);
//  - the load enters the driven gear's equations: at 8.3 Hz, far below the bearing modes,
//    the driven bearing passes it on to its housing quasi-statically (regression slope of
//    the driven bearing's x force on F_x: 1 within 5 %; the mesh-frequency friction is the
//    noise), and the driver's bearing does not see it (|slope| < 0.05; x is across the line
//    of action, where only flank friction couples the gears).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "config/params.hpp"
#include "sim/coupling/coupled_simulation.hpp"
#include "sim/coupling/dem_damper.hpp"
#include "sim/gear/gear_case.hpp"

using namespace pdrig::sim;

namespace {

double regression_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= x.size();
  my /= y.size();
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  return sxy / sxx;
}

}  // namespace

TEST(DrivenGearDamper, a_pinned_bed_loads_the_driven_gear_with_the_centripetal_reaction_at_its_speed) {
  const std::filesystem::path file = std::filesystem::path(PDRIG_SOURCE_DIR) / "config/sim/quick.json";
  nlohmann::json j = pdrig::config::load_json_file(file);
  const double rpm = 1500, fs = 6400;
  auto gp = gear::load_gear_pair(pdrig::config::Params::from_json(j["gear_pair"], "quick.json: gear_pair"), rpm);
  (void)gear::load_housing(pdrig::config::Params::from_json(j["housing"], "quick.json: housing"), gp);
  gp.damper_gear = 2;
  const gear::GearPairModel model(gp);
  const double ratio = static_cast<double>(gp.geometry.driver_teeth) / gp.geometry.driven_teeth;
  const double omega2 = rpm * ratio * 2 * std::numbers::pi / 60;

  nlohmann::json damper = j["damper"];
  damper["gravity_m_per_s2"] = {0, 0, 0};
  auto setup = coupling::make_dem_damper(damper, "quick.json", file.parent_path(), -rpm * ratio, 0.3, 1 / fs,
                                         j["coupling"]["dem_steps_per_interval"].get<int>(),
                                         j["coupling"]["cavity_length_m"].get<double>());
  coupling::CoupledOptions o;
  o.coupling_interval_s = setup.coupling_interval_s;
  o.sample_rate_hz = fs;
  o.warmup_s = 0.05;    // the bed is thrown outward and settles (about 25 ms to cross the cavity)
  o.duration_s = 0.12;  // one driven revolution
  o.sensor_gear = 2;
  const auto r = coupling::run_coupled(model, *setup.damper, o);

  const auto& e = setup.damper->engine();
  const double rho = damper["materials"][0]["density_kg_per_m3"].get<double>();
  double mass = 0;
  Eigen::Vector2d rc = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < e.size(); ++i) {
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * std::pow(e.radius(i), 3);
    mass += m;
    rc += m * Eigen::Vector2d(e.position(i).x(), e.position(i).y());
  }
  rc /= mass;
  mass *= setup.load_scale;
  const double expected = mass * omega2 * omega2 * rc.norm();

  const std::size_t n = r.damper_torque_n_m.size();
  ASSERT_GT(n, 700u);
  std::vector<double> t(n), angle(n), fx(n), driven_bx(n), driver_bx(n);
  double magnitude = 0, phase_error = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double f_x = r.damper_force_n[2 * k], f_y = r.damper_force_n[2 * k + 1];
    t[k] = o.warmup_s + (k + 1) / fs;
    angle[k] = std::atan2(f_y, f_x);
    if (k > 0) angle[k] += std::round((angle[k - 1] - angle[k]) / (2 * std::numbers::pi)) * 2 * std::numbers::pi;
    magnitude += std::hypot(f_x, f_y) / n;
    fx[k] = f_x;
    driver_bx[k] = r.sensors.bearing_force_n[6 * k];
    driven_bx[k] = r.sensors.bearing_force_n[6 * k + 3];
  }
  // The driven gear's nominal angle about +z plus the bed's angle in its frame, against F's.
  for (std::size_t k = 0; k < n; ++k) {
    const double nominal = -omega2 * t[k] + std::atan2(rc.y(), rc.x());
    phase_error += std::remainder(angle[k] - nominal, 2 * std::numbers::pi) / n;
  }
  const double slope = regression_slope(t, angle);
  std::printf("particles %zu, M %.3f kg, |r_c| %.4f m; slope %.3f rad/s (expected %.3f); |F| %.1f N (expected %.1f); "
              "phase %.4f rad\n", e.size(), mass, rc.norm(), slope, -omega2, magnitude, expected, phase_error);
  EXPECT_NEAR(slope, -omega2, 0.01 * omega2);
  EXPECT_NEAR(magnitude, expected, 0.03 * expected);
  EXPECT_LT(std::abs(phase_error), 0.03);
  const double driven_slope = regression_slope(fx, driven_bx), driver_slope = regression_slope(fx, driver_bx);
  std::printf("bearing x force against F_x: driven %.4f, driver %.4f\n", driven_slope, driver_slope);
  EXPECT_NEAR(driven_slope, 1.0, 0.05);
  EXPECT_LT(std::abs(driver_slope), 0.05);
}
