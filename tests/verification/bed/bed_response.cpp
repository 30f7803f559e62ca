// Verification of pdrig bed-response (sim/bed/bed_response.hpp) against closed forms.
//
// 1. One sphere resting on the outer cavity wall, pressed by the centrifugal field alone
//    (no gravity): preload F0 = m w^2 rho (rho: the sphere centre's distance from the gear
//    axis). On the flat wall facet (R* = R, wall mass infinite) Hertz gives
//    F = 4/3 E* sqrt(R) d^(3/2), linearised at F0: k = dF/dd = (6 E*^2 R F0)^(1/3)
//    (Johnson, Contact Mechanics, ch. 4), so the sphere is a mass on a spring k to the wall
//    and, shaken radially, its effective mass is the base-excited oscillator's
//      M(f) = m / (1 - (f/f_c)^2),   f_c = sqrt(k/m) / (2 pi)
//    (undamped; with the contact's viscous damping, zeta = sqrt(5/6) |beta| = 0.031 at
//    e = 0.9, the peak of |M| lies within zeta^2 = 0.1 % of f_c; the centrifugal field's own
//    negative stiffness -m w^2 moves f_c by (w^2 / w_c^2) / 2 < 0.01 %). The excitation,
//    1 m/s^2 RMS over some 400 lines, moves the contact force by well under 1 % of F0
//    (far below lift-off, where the linearisation holds). Checked at two stiffness scales
//    (k goes as E*^(2/3), so f_c as scale^(1/3)): the peak of |M| within 2 % of f_c
//    (the line spacing is 0.6-1.3 % of f_c, so the peak line lies within half of it), and
//    M -> m well below f_c (3 %, at f < f_c / 4: m / (1 - 1/16) = 1.067 m, so Re M within 3 %
//    of the closed form there).
// 2. A frozen bed (the particles glued after the fill: a rigid body) has M = bed mass at
//    every line, real; 1 % (the estimator is exact for a rigid body: the residual is round-off
//    and the slice's load scale; a wrong scale, sign or direction is off by far more).
// 3. The energy balance closes: the work of the walls' prescribed motion plus gravity's equals
//    the dissipated energy plus the change of the kinetic, elastic and centrifugal potential
//    energy (gear-fixed frame; constant speed, so no angular-acceleration work), to first
//    order in the time step, within 1 % of the dissipated energy as dt -> 0 (test below).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/bed/bed_response.hpp"
#include "sim/case/sim_case.hpp"
#include "tests/support/temp_dir.hpp"

using namespace pdrig::sim;

namespace {

constexpr double kPi = std::numbers::pi;
const std::filesystem::path kQuick = std::filesystem::path(PDRIG_SOURCE_DIR) / "config/sim/quick.json";

// Tungsten sphere, aluminium wall (the quick case's materials).
constexpr double kRadius = 1e-3, kRho = 19350, kEw = 3.24e11, kNuW = 0.28, kEa = 7.1e10, kNuA = 0.33;
constexpr int kSegments = 96;
constexpr double kCavityRadius = 0.035, kAxisRadius = 0.1;

double e_star(double scale) { return 1.0 / ((1 - kNuW * kNuW) / (scale * kEw) + (1 - kNuA * kNuA) / (scale * kEa)); }

struct OneSphere {
  SimCase c;
  double mass_kg, rho_m, fc_hz;
};

// One sphere at rest on the middle of a wall facet, in a short closed cavity whose axis is
// turned so that the facet's centre lies on the radial line (the facet between the mesh
// vertices at 0 and 2 pi / segments has its centre at pi / segments); `extra`: further --set
// overrides.
OneSphere one_sphere(double scale, double rpm, std::vector<std::string> extra = {}) {
  const double phi = kPi / kSegments;
  const double w = rpm * 2 * kPi / 60;
  const double m = kRho * 4.0 / 3.0 * kPi * std::pow(kRadius, 3);
  const double apothem = kCavityRadius * std::cos(phi);
  // Static overlap at the preload (iterate: the preload depends on rho, rho on the overlap).
  double rho = kAxisRadius + apothem - kRadius, overlap = 0;
  for (int it = 0; it < 5; ++it) {
    const double f0 = m * w * w * rho;
    overlap = std::pow(3 * f0 / (4 * e_star(scale) * std::sqrt(kRadius)), 2.0 / 3.0);
    rho = kAxisRadius + apothem - kRadius + overlap;
  }
  const double f0 = m * w * w * rho;
  const double k = std::cbrt(6 * e_star(scale) * e_star(scale) * kRadius * f0);
  const double cx = kAxisRadius * std::cos(phi), cy = kAxisRadius * std::sin(phi);
  const double px = (kAxisRadius + apothem - kRadius + overlap) * std::cos(phi);
  const double py = (kAxisRadius + apothem - kRadius + overlap) * std::sin(phi);
  auto num = [](double v) {
    char t[64];
    std::snprintf(t, sizeof t, "%.17g", v);
    return std::string(t);
  };
  std::vector<std::string> set = {
      "damper.periodic_z_m=null",
      "damper.walls.length_m=0.01",
      "damper.walls.caps=true",
      "damper.walls.axial_divisions=1",
      "damper.walls.base_centre_m=[" + num(cx) + "," + num(cy) + ",0]",
      "coupling.cavity_length_m=0.01",
      "damper.gravity_m_per_s2=[0,0,0]",
      "damper.interactions.1.restitution=0.9",
      "damper.stiffness_scale=" + num(scale),
      "damper.particles={\"material\":\"tungsten\",\"source\":\"list\",\"radius_m\":0.001,\"list\":[{\"position_m\":[" +
          num(px) + "," + num(py) + ",0.005]}]}",
      "output.sample_rate_hz=12800",
      "output.warmup_revolutions=1",
      "runs.filling_rates=[0]"};
  set.insert(set.end(), extra.begin(), extra.end());
  return {load_sim_case(kQuick, set), m, rho, std::sqrt(k / m) / (2 * kPi)};
}

bed::BedResponseOptions shaken(double rpm, double lo, double hi, double duration) {
  bed::BedResponseOptions o;
  o.speed_rpm = rpm;
  o.direction = bed::Direction::radial;
  o.band_lo_hz = lo;
  o.band_hi_hz = hi;
  o.level_m_per_s2 = 1.0;
  o.duration_s = duration;
  o.periods = 4;
  o.threads = 1;
  return o;
}

void expect_resonance(double scale) {
  const double rpm = 1000;
  const OneSphere s = one_sphere(scale, rpm);
  SCOPED_TRACE("stiffness scale " + std::to_string(scale) + ", f_c " + std::to_string(s.fc_hz) + " Hz");
  const auto r = bed::run_bed_response(s.c, shaken(rpm, 100, 5000, 0.32));
  EXPECT_EQ(r.particles, 1);
  std::size_t peak = 0;
  double peak_abs = 0;
  for (std::size_t i = 0; i < r.frequency_hz.size(); ++i) {
    const double a = std::hypot(r.effective_mass_real_kg[i], r.effective_mass_imag_kg[i]);
    if (a > peak_abs) peak_abs = a, peak = i;
  }
  EXPECT_NEAR(r.frequency_hz[peak], s.fc_hz, 0.02 * s.fc_hz);
  EXPECT_GT(peak_abs, 5 * s.mass_kg);  // a resonance, not a ripple
  for (std::size_t i = 0; i < r.frequency_hz.size(); ++i) {
    const double f = r.frequency_hz[i];
    if (f > s.fc_hz / 4) break;
    const double closed = s.mass_kg / (1 - (f / s.fc_hz) * (f / s.fc_hz));
    EXPECT_NEAR(r.effective_mass_real_kg[i], closed, 0.03 * closed) << f << " Hz";
  }
  EXPECT_NEAR(r.bed_mass_kg, s.mass_kg, 1e-9 * s.mass_kg);
}

}  // namespace

TEST(BedResponse, one_sphere_on_the_wall_resonates_at_the_linearised_hertz_frequency_at_E_over_1000) {
  expect_resonance(1e-3);
}

TEST(BedResponse, one_sphere_on_the_wall_resonates_at_the_linearised_hertz_frequency_at_E_over_10000) {
  expect_resonance(1e-4);
}

TEST(BedResponse, a_frozen_bed_has_the_bed_mass_at_every_frequency) {
  // The quick case's 5.8 mm periodic slice at 10 % fill, 300 rpm with gravity: glued where
  // the fill put them (no warm-up), the particles are a rigid body of mass N m x 130 / 5.8.
  const SimCase c = load_sim_case(kQuick, {"output.warmup_revolutions=0"});
  auto o = shaken(300, 50, 3000, 0.1);
  o.filling_rate = 0.1;
  o.frozen = true;
  for (auto dir : {bed::Direction::radial, bed::Direction::tangential, bed::Direction::axial}) {
    o.direction = dir;
    const auto r = bed::run_bed_response(c, o);
    const double m = kRho * 4.0 / 3.0 * kPi * std::pow(kRadius, 3);
    const double expected = static_cast<double>(r.particles) * m * 0.13 / 0.0058;
    ASSERT_GT(r.particles, 100);
    EXPECT_NEAR(r.bed_mass_kg, expected, 1e-6 * expected);
    for (std::size_t i = 0; i < r.frequency_hz.size(); ++i) {
      EXPECT_NEAR(r.effective_mass_real_kg[i], expected, 0.01 * expected) << bed::direction_name(dir) << " " << r.frequency_hz[i] << " Hz";
      EXPECT_NEAR(r.effective_mass_imag_kg[i], 0, 0.01 * expected) << bed::direction_name(dir) << " " << r.frequency_hz[i] << " Hz";
    }
  }
}

namespace {

// A small bed (3 % of the quick case's slice, 99 spheres, E/1000) at 1000 rpm after one
// revolution of settling, shaken radially and tangentially at 20 m/s^2 RMS, its record run at
// a step and at half of it FROM THE SAME SETTLED STATE (--record-step-divisor 1 and 2: the
// settling and the transient period at the first step). The engine's energy book is first
// order in dt (its dissipation and work sums take the forces' work with each step's velocity
// at one instant), so the residual must halve with the step (ratio 1.5-2.5), and its
// Richardson extrapolation to dt -> 0, 2 r(dt/2) - r(dt), must be within 1 % of the
// dissipated energy. (Settled at each step separately, as this test did until session 12,
// the two records started from different beds: one still compacting dissipated twice the
// other's energy, and the ratio measured the beds, not the step: 3.3-3.5 once the DEM's wrap
// and concave-edge fixes changed the settling.)
// `rolling` false: without rolling resistance, at 0.04 and 0.02 T_R (at the case's 0.2 T_R
// a tangential slip event that happens at one step and not at the other changes the
// trajectory, and the pair no longer measures the step's error alone).
// `rolling` true: the quick case's rolling resistance (mu_r = 0.01), at 0.1 and 0.05 T_R.
// Measured (session 12): radial -2.55 / -1.27 %, tangential -4.44 / -2.26 %; without rolling
// resistance at 0.04 / 0.02 T_R radial -0.90 / -0.45 %, tangential -1.38 / -0.69 %.
// The constant rolling torque of a pinned sphere flips its spin
// every step; the book takes the torques' work with the full-step spin (integrator.cpp,
// docs/bed-response.md "Energy balance"). With the half-step spin it overstated the
// dissipation, and this test failed: extrapolation -1.6 % radial, +5.1 % tangential
// (residual -32 / -17 % and -25 / -10 %); with the rolling torque's work alone moved to
// the full-step spin +1.5 % and +1.4 %.
void expect_balance_closes_to_first_order(bool rolling) {
  std::vector<std::string> base = {"output.warmup_revolutions=1"};
  if (!rolling) {
    base.push_back("damper.interactions.0.rolling_friction=0");
    base.push_back("damper.interactions.1.rolling_friction=0");
  }
  base.push_back(std::string("damper.time_step.rayleigh_fraction=") + (rolling ? "0.1" : "0.04"));
  auto o = shaken(1000, 50, 3000, 0.04);
  o.filling_rate = 0.03;
  o.level_m_per_s2 = 20;
  for (auto dir : {bed::Direction::radial, bed::Direction::tangential}) {
    o.direction = dir;
    double residual[2];
    for (int h = 0; h < 2; ++h) {
      o.record_step_divisor = 1 + h;
      const auto r = bed::run_bed_response(load_sim_case(kQuick, base), o);
      ASSERT_GT(r.energy.dissipated_j, 0);
      if (rolling)
        ASSERT_GT(r.energy.dissipated_rolling_j, 0.05 * r.energy.dissipated_j);
      else
        ASSERT_EQ(r.energy.dissipated_rolling_j, 0);
      residual[h] = r.energy.residual_fraction();
      SCOPED_TRACE(bed::direction_name(dir));
      // The walls' work closes the balance (the terms are of the same order: leaving out
      // the centrifugal potential or the elastic energy would not).
      EXPECT_GT(std::abs(r.energy.centrifugal_potential_change_j), 0.1 * r.energy.dissipated_j);
      std::printf("%s, dt %.3g s: walls %.4g J, gravity %.3g J, dissipated %.4g J (rolling %.3g J), kinetic %.3g J, "
                  "elastic %.3g J, centrifugal %.3g J, residual %.3g %%\n",
                  bed::direction_name(dir), r.dt_s, r.energy.wall_work_j, r.energy.gravity_work_j, r.energy.dissipated_j,
                  r.energy.dissipated_rolling_j, r.energy.kinetic_change_j, r.energy.elastic_change_j,
                  r.energy.centrifugal_potential_change_j, 100 * residual[h]);
    }
    const double ratio = residual[0] / residual[1];
    EXPECT_GT(ratio, 1.5) << bed::direction_name(dir);
    EXPECT_LT(ratio, 2.5) << bed::direction_name(dir);
    EXPECT_LT(std::abs(2 * residual[1] - residual[0]), 0.01) << bed::direction_name(dir);
  }
}

}  // namespace

TEST(BedResponse, the_energy_balance_of_a_shaken_bed_closes_to_first_order_in_the_time_step) {
  expect_balance_closes_to_first_order(false);
}

TEST(BedResponse, the_energy_balance_with_rolling_resistance_closes_to_first_order_in_the_time_step) {
  expect_balance_closes_to_first_order(true);
}

// The study's step (docs/dem-config.md, "The Rayleigh fraction the study uses"), kept at
// reduced cost: a small bed (3 % of the quick case's slice, 99 spheres) at REAL stiffness and
// 1000 rpm settles at 0.6 T_R, then its record runs at 0.6 T_R / 3 (the study's 0.2 T_R) and
// / 6 (0.1 T_R) FROM THAT ONE STATE (--record-step-divisor), shaken at 20 m/s^2 RMS, 100-3000
// Hz. A step the study may use must leave what it reads unchanged: the effective mass M(f)
// (the bed's load on the gear; RMS of |M_0.2 - M_0.1| over the lines below 1 % of the bed
// mass) and the walls' power (within 5 %: on this small bed the rolling creep moves it 3.0 %
// tangentially; the study's 1 % is for the paper slice, docs/dem-config.md), with the case's
// rolling resistance. The book's dissipation is held to 1 % only without rolling resistance:
// with it, the constant rolling torque of a sphere at rest flips its spin every step and the
// bed creeps (compacts) at a rate first order in the step, which the book rightly books
// (docs/dem-config.md). Measured (session 13): M(f) 0.20 / 0.17 % of the bed mass (radial /
// tangential), walls' power 0.33 / 3.0 %; without rolling resistance the book 0.21 % (with it
// +60 % radially: the creep).
TEST(BedResponse, at_real_stiffness_the_study_step_leaves_the_beds_response_as_at_half_of_it) {
  const std::vector<std::string> real = {"damper.stiffness_scale=1", "damper.time_step.rayleigh_fraction=0.6",
                                         "output.warmup_revolutions=1"};
  std::vector<std::string> no_rolling = real;
  no_rolling.push_back("damper.interactions.0.rolling_friction=0");
  no_rolling.push_back("damper.interactions.1.rolling_friction=0");
  auto o = shaken(1000, 50, 3000, 0.02);
  o.periods = 2;
  o.filling_rate = 0.03;
  o.level_m_per_s2 = 20;
  auto run = [&](const std::vector<std::string>& set, bed::Direction dir, int k) {
    o.direction = dir;
    o.record_step_divisor = k;
    return bed::run_bed_response(load_sim_case(kQuick, set), o);
  };
  for (auto dir : {bed::Direction::radial, bed::Direction::tangential}) {
    SCOPED_TRACE(bed::direction_name(dir));
    const auto a = run(real, dir, 3), b = run(real, dir, 6);
    ASSERT_EQ(a.particles, b.particles);
    ASSERT_GT(a.particles, 50);
    EXPECT_NEAR(a.dt_s, 2 * b.dt_s, 1e-12 * a.dt_s);
    EXPECT_NEAR(a.dt_s / a.rayleigh_time_s, 0.2, 0.01);
    ASSERT_EQ(a.frequency_hz.size(), b.frequency_hz.size());
    double sq = 0;
    for (std::size_t i = 0; i < a.frequency_hz.size(); ++i)
      sq += std::pow(a.effective_mass_real_kg[i] - b.effective_mass_real_kg[i], 2) +
            std::pow(a.effective_mass_imag_kg[i] - b.effective_mass_imag_kg[i], 2);
    const double change = std::sqrt(sq / static_cast<double>(a.frequency_hz.size())) / b.bed_mass_kg;
    std::printf("%s: M(f) change %.3g %% of the bed mass, walls' power %.4g / %.4g W, book %.4g / %.4g W\n",
                bed::direction_name(dir), 100 * change, a.wall_power_w, b.wall_power_w, a.dissipated_power_w,
                b.dissipated_power_w);
    EXPECT_LT(change, 0.01);
    ASSERT_GT(b.wall_power_w, 0);
    EXPECT_NEAR(a.wall_power_w, b.wall_power_w, 0.05 * b.wall_power_w);
  }
  const auto a = run(no_rolling, bed::Direction::radial, 3), b = run(no_rolling, bed::Direction::radial, 6);
  ASSERT_GT(b.dissipated_power_w, 0);
  std::printf("radial without rolling resistance: book %.4g / %.4g W\n", a.dissipated_power_w, b.dissipated_power_w);
  EXPECT_NEAR(a.dissipated_power_w, b.dissipated_power_w, 0.01 * b.dissipated_power_w);
}

// One sphere pinned on the wall by the centrifugal field (the resonance test's set-up at
// E/1000, with the quick case's rolling resistance mu_r = 0.01 on its wall contact),
// shaken radially at 1 m/s^2 RMS, far below lift-off: it hardly rolls, so the walls' work
// goes into the contact's dashpot and the book must equal it. The book is first order in
// dt through the dashpot (without rolling resistance its residual is -6.6 % at 0.2 T_R), so
// at 0.1 and 0.05 T_R the residual must halve (ratio 1.5-2.5) and extrapolate to within
// 1 % of the dissipated energy, and at 0.05 T_R the book must lie within 4 % of the walls'
// work (twice the dashpot's first-order error there). With the torques' work at the
// half-step spin (which flips sign each step while the sphere is pinned) the book said 1.7
// times the walls' work at 0.2 T_R even with the rolling torque's own work at the full-step
// spin: the friction force's lever torque on the chattering spin (integrator.cpp).
TEST(BedResponse, one_sphere_pinned_on_the_wall_with_rolling_resistance_books_the_walls_work) {
  double residual[2];
  const char* fractions[2] = {"0.1", "0.05"};
  for (int h = 0; h < 2; ++h) {
    const OneSphere s = one_sphere(1e-3, 1000, {std::string("damper.time_step.rayleigh_fraction=") + fractions[h]});
    const auto r = bed::run_bed_response(s.c, shaken(1000, 100, 5000, 0.08));
    ASSERT_EQ(r.particles, 1);
    std::printf("%s T_R: walls %.4g J, dissipated %.4g J (normal %.3g, friction %.3g, rolling %.3g), kinetic %.3g J, "
                "elastic %.3g J, centrifugal %.3g J, residual %.3g %%\n",
                fractions[h], r.energy.wall_work_j, r.energy.dissipated_j, r.energy.dissipated_normal_j,
                r.energy.dissipated_friction_j, r.energy.dissipated_rolling_j, r.energy.kinetic_change_j,
                r.energy.elastic_change_j, r.energy.centrifugal_potential_change_j, 100 * r.energy.residual_fraction());
    ASSERT_GT(r.energy.wall_work_j, 0);
    ASSERT_NE(r.energy.dissipated_rolling_j, 0);  // the rolling torque acts
    residual[h] = r.energy.residual_fraction();
    if (h == 1) {
      EXPECT_NEAR(r.energy.dissipated_j, r.energy.wall_work_j, 0.04 * r.energy.wall_work_j);
    }
  }
  const double ratio = residual[0] / residual[1];
  EXPECT_GT(ratio, 1.5);
  EXPECT_LT(ratio, 2.5);
  EXPECT_LT(std::abs(2 * residual[1] - residual[0]), 0.01);
}

TEST(BedResponse, bad_options_name_the_option_and_the_value) {
  const SimCase c = load_sim_case(kQuick);
  auto o = shaken(300, 50, 3000, 0.1);
  auto message = [&](const bed::BedResponseOptions& x) {
    try {
      bed::check_bed_response(c, x);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto b = o;
  b.band_hi_hz = 3200;
  EXPECT_NE(message(b).find("--band 50.0:3200.0"), std::string::npos) << message(b);
  b = o;
  b.level_m_per_s2 = 0;
  EXPECT_NE(message(b).find("--level-m-s2 0"), std::string::npos) << message(b);
  b = o;
  b.duration_s = -1;
  EXPECT_NE(message(b).find("--duration-s -1"), std::string::npos) << message(b);
  const SimCase listed = load_sim_case(
      kQuick, {"damper.particles={\"material\":\"tungsten\",\"source\":\"list\",\"radius_m\":0.001,\"list\":[{\"position_m\":[0.12,0,0.003]}]}"});
  b = o;
  b.filling_rate = 0.88;
  try {
    bed::check_bed_response(listed, b);
    ADD_FAILURE() << "--fill with a list source accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("--fill 0.88"), std::string::npos) << e.what();
  }
  const SimCase none = load_sim_case(kQuick, {"damper=null", "coupling=null", "runs.filling_rates=[0]"});
  EXPECT_NE(message(o).find("no error"), std::string::npos);
  try {
    bed::check_bed_response(none, o);
    ADD_FAILURE() << "a case without a damper accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no damper"), std::string::npos) << e.what();
  }
}

// The energy-balance warning (app/energy_balance_warning.hpp, docs/bed-response.md "Energy
// balance"): the 99-sphere bed of the balance tests at 1000 rpm closes within 6 % at 0.2 T_R
// (the book's first-order error, above) and must give no warning; at rayleigh_fraction 0.8
// the explicit step is far too coarse for its contacts (the balance leaves several times the
// booked dissipation unexplained) and the CLI must say so on stderr, naming the point, the
// residual's share and the option to change.
TEST(BedResponse, the_cli_warns_when_the_energy_balance_does_not_close) {
  pdrig::test::TempDir dir;
  auto run = [&](const std::string& fraction) {
    return pdrig::test::run_command("OMP_NUM_THREADS=1 " + std::string(PDRIG_BINARY) + " bed-response --config " +
                             std::string(PDRIG_SOURCE_DIR) +
                             "/config/sim/quick.json --speed-rpm 1000 --fill 0.03 --direction radial --band 50:3000 "
                             "--level-m-s2 20 --duration-s 0.04 --periods 4 --threads 1 --quiet "
                             "--set output.warmup_revolutions=1 --set damper.time_step.rayleigh_fraction=" +
                             fraction + " --out " + (dir / ("p" + fraction + ".h5")).string() + " 2>&1");
  };
  const std::string fine = run("0.2"), coarse = run("0.8");
  EXPECT_EQ(fine.find("WARNING"), std::string::npos) << fine;
  EXPECT_NE(coarse.find("WARNING: 1000rpm-3%-radial: the particles' energy balance leaves"), std::string::npos) << coarse;
  EXPECT_NE(coarse.find("damper.time_step.rayleigh_fraction"), std::string::npos) << coarse;
}
