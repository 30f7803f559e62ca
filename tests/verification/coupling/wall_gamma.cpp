// Gamma by component from the cavity wall (sim/coupling/wall_gamma.hpp) for wall motions
// known in closed form. The damper: a 70 mm tube (96 facets, no caps) with its axis at
// r_c = 0.10 m, particles of sliding friction 0.25 on the wall (0.4 on each other, so the
// wrong pair would show), gravity 9.81 m/s^2 in the plane, the gear at omega_n = 10 pi rad/s
// (300 rpm): field F = omega_n^2 r_c - g = 10 pi^2 - 9.81 = 88.886 m/s^2.
// Sampling: 6400 Hz over 1 s, so every harmonic below (5 to 60 Hz) makes whole periods and
// the discrete means of cos(2 pi k t) vanish: the means below hold to round-off (1e-12).
//  1. Hub vibration at constant speed, a_c = (0, A sin 2 pi f t) inertial, theta = omega_n t.
//     Gear-fixed: R^T a_c = A sin(2 pi f t) (sin theta, cos theta); the cavity's radial axis
//     is x, so a_r = A sin(2 pi f t) sin(omega_n t), a_t = A sin(2 pi f t) cos(omega_n t) and
//     <a_r^2> = <a_t^2> = A^2 / 4 (f = 25 Hz, 2 f +- 2 f_n = 40, 60 Hz): RMS A / 2. Peak of
//     a_r: A at t = 0.05 s (both sines 1, on the grid). Gamma: RMS / F, tangential / (0.25 F).
//  2. Torsional vibration, theta = omega_n t + Th sin W t: alpha = -Th W^2 sin W t,
//     omega^2 - omega_n^2 = 2 omega_n d + d^2 with d = Th W cos W t. At a wall point p,
//     a_r = -(omega^2 - omega_n^2) p_x - alpha p_y, a_t = alpha p_x - (omega^2 - omega_n^2) p_y;
//     over the tube (vertices uniform in angle at radius R = 0.035 m about (r_c, 0)):
//     <p_x^2> = r_c^2 + R^2 / 2, <p_y^2> = R^2 / 2, <p_x p_y> = 0, and over time
//     <alpha^2> = Th^2 W^4 / 2, <(omega^2 - omega_n^2)^2> = 2 omega_n^2 (Th W)^2 + 3 (Th W)^4 / 8.
//  2b. Hub and torsional vibration together, correlated: a_c = (A sin 2 pi f t, 0), theta =
//     omega_n t, alpha = K cos w_d t with w_d = 2 pi f - omega_n. Gear-fixed R^T a_c =
//     a_x (cos theta, -sin theta), and -a_x sin theta = -(A/2)(cos w_d t - cos w_s t), so
//     <a_t^2> = A^2/4 + (K^2/2) <p_x^2> - r_c A K / 2 (the cross term needs <p_x> = r_c and
//     tells R^T from R, which flips its sign), <a_r^2> = A^2/4 + (K^2/2) <p_y^2>.
//  3. Deforming walls (elastic_walls "full"): the gear steady, each vertex at angle phi round
//     the cavity axis given the elastic acceleration B cos 2phi sin(2 pi f t) e_rho(phi) +
//     C sin(2 pi f2 t) z: a_r = B cos 2phi cos phi sin(..), a_t = B cos 2phi sin phi sin(..),
//     <cos^2 2phi cos^2 phi> = <cos^2 2phi sin^2 phi> = 1/4 over 96 facets, <sin^2> = 1/2:
//     RMS B / (2 sqrt 2) radial and tangential, C / sqrt 2 axial, axial peak C.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "config/params.hpp"
#include "sim/coupling/dem_damper.hpp"

using namespace pdrig::sim;
using std::numbers::pi;

namespace {

constexpr double kRc = 0.10, kR = 0.035, kG = 9.81, kMu = 0.25, kRate = 6400;
const double kOmega = 10 * pi;
const double kField = kOmega * kOmega * kRc - kG;

std::unique_ptr<coupling::DemDamper> tube_damper(double speed_rpm = 300) {
  const nlohmann::json j = {
      {"materials",
       {{{"name", "tungsten"}, {"youngs_modulus_pa", 3.24e11}, {"poisson_ratio", 0.28}, {"density_kg_per_m3", 19350}},
        {{"name", "aluminium"}, {"youngs_modulus_pa", 7.1e10}, {"poisson_ratio", 0.33}, {"density_kg_per_m3", 2810}}}},
      {"interactions",
       {{{"materials", {"tungsten", "tungsten"}}, {"restitution", 0.5}, {"sliding_friction", 0.4}, {"rolling_friction", 0.01}},
        {{"materials", {"tungsten", "aluminium"}}, {"restitution", 0.5}, {"sliding_friction", kMu}, {"rolling_friction", 0.01}}}},
      {"contact", {{"model", "hertz_mindlin"}}},
      {"stiffness_scale", 0.001},
      {"time_step", {{"rayleigh_fraction", 0.2}}},
      {"skin_m", 0.0004},
      {"resort_interval", 20},
      {"gravity_m_per_s2", {0, -kG, 0}},
      {"walls",
       {{"material", "aluminium"}, {"kind", "capped_cylinder"}, {"radius_m", kR}, {"length_m", 0.01},
        {"base_centre_m", {kRc, 0, 0}}, {"segments", 96}, {"axial_divisions", 2}, {"caps", false}}},
      {"particles",
       {{"material", "tungsten"}, {"source", "list"}, {"radius_m", 0.001}, {"list", {{{"position_m", {kRc, 0, 0.005}}}}}}}};
  auto setup = coupling::make_dem_damper(j, "wall_gamma test", ".", speed_rpm, std::nullopt, 1 / kRate, 4, 0.01);
  EXPECT_DOUBLE_EQ(setup.wall_friction, kMu);
  return std::move(setup.damper);
}

double t_of(int i) { return i / kRate; }

// The gear turning steadily at omega_n, at time t.
coupling::GearMotion turning(double t) {
  coupling::GearMotion g;
  g.t_s = t;
  g.angle_rad = kOmega * t;
  g.speed_rad_per_s = kOmega;
  return g;
}

}  // namespace

TEST(WallGamma, hub_vibration_at_constant_speed_gives_a_quarter_of_its_square_radially_and_tangentially) {
  auto d = tube_damper();
  const double a = 3.0, f = 25;
  double tangential_peak = 0;  // the closed form a_t on the same grid
  for (int i = 0; i < 6400; ++i) {
    const double t = t_of(i);
    coupling::GearMotion g = turning(t);
    g.centre_acceleration_m_per_s2 = {0, a * std::sin(2 * pi * f * t)};
    d->sample_wall_acceleration(g);
    tangential_peak = std::max(tangential_peak, std::abs(a * std::sin(2 * pi * f * t) * std::cos(kOmega * t)));
  }
  const auto w = d->wall_gamma();
  ASSERT_TRUE(w);
  EXPECT_EQ(w->samples, 6400);
  EXPECT_NEAR(w->radius_m, kRc, 1e-15);
  EXPECT_NEAR(w->field_m_per_s2, kField, 1e-12);
  EXPECT_DOUBLE_EQ(w->gravity_m_per_s2, kG);
  EXPECT_DOUBLE_EQ(w->friction, kMu);
  EXPECT_NEAR(w->radial_rms_m_per_s2, a / 2, 1e-12);
  EXPECT_NEAR(w->tangential_rms_m_per_s2, a / 2, 1e-12);
  EXPECT_EQ(w->axial_rms_m_per_s2, 0.0);
  EXPECT_NEAR(w->radial_peak_m_per_s2, a, 1e-12);
  EXPECT_NEAR(w->tangential_peak_m_per_s2, tangential_peak, 1e-12);
  EXPECT_NEAR(w->gamma_radial_rms(), a / 2 / kField, 1e-14);
  EXPECT_NEAR(w->gamma_tangential_rms(), a / 2 / (kMu * kField), 1e-14);
  EXPECT_NEAR(w->gamma_radial_peak(), a / kField, 1e-14);
  EXPECT_EQ(w->gamma_axial_rms(), 0.0);
}

TEST(WallGamma, torsional_vibration_acts_through_the_euler_and_the_centrifugal_change_over_the_wall) {
  auto d = tube_damper();
  const double th = 1e-4, wv = 2 * pi * 25;
  for (int i = 0; i < 6400; ++i) {
    const double t = t_of(i);
    coupling::GearMotion g;
    g.t_s = t;
    g.angle_rad = kOmega * t + th * std::sin(wv * t);
    g.speed_rad_per_s = kOmega + th * wv * std::cos(wv * t);
    g.angular_acceleration_rad_per_s2 = -th * wv * wv * std::sin(wv * t);
    d->sample_wall_acceleration(g);
  }
  const auto w = d->wall_gamma();
  ASSERT_TRUE(w);
  const double px2 = kRc * kRc + kR * kR / 2, py2 = kR * kR / 2;
  const double alpha2 = th * th * std::pow(wv, 4) / 2;
  const double dw = th * wv, dw2sq = 2 * kOmega * kOmega * dw * dw + 3 * std::pow(dw, 4) / 8;
  const double radial = std::sqrt(dw2sq * px2 + alpha2 * py2), tangential = std::sqrt(alpha2 * px2 + dw2sq * py2);
  EXPECT_NEAR(w->radial_rms_m_per_s2, radial, 1e-12 * radial);
  EXPECT_NEAR(w->tangential_rms_m_per_s2, tangential, 1e-12 * tangential);
  EXPECT_EQ(w->axial_rms_m_per_s2, 0.0);
  EXPECT_NEAR(w->gamma_tangential_rms(), tangential / (kMu * kField), 1e-12 * tangential / (kMu * kField));
  // The outermost wall point (r_c + R, 0) feels the largest tangential acceleration, alpha (r_c + R),
  // and |alpha| reaches Th W^2 at sin W t = +-1 (t = 0.01 s, on the grid); the centrifugal
  // change there is -2 omega_n d p_y - d^2 p_y = 0 (d = 0, p_y = 0).
  EXPECT_NEAR(w->tangential_peak_m_per_s2, th * wv * wv * (kRc + kR), 1e-9 * th * wv * wv * (kRc + kR));
}

TEST(WallGamma, hub_and_torsional_vibration_correlate_through_the_tangential_component) {
  auto d = tube_damper();
  const double a = 3.0, f = 25, k = 20, wd = 2 * pi * f - kOmega;
  for (int i = 0; i < 6400; ++i) {
    const double t = t_of(i);
    coupling::GearMotion g = turning(t);
    g.centre_acceleration_m_per_s2 = {a * std::sin(2 * pi * f * t), 0};
    g.angular_acceleration_rad_per_s2 = k * std::cos(wd * t);
    d->sample_wall_acceleration(g);
  }
  const auto w = d->wall_gamma();
  ASSERT_TRUE(w);
  const double px2 = kRc * kRc + kR * kR / 2, py2 = kR * kR / 2;
  const double tangential = std::sqrt(a * a / 4 + k * k / 2 * px2 - kRc * a * k / 2);
  const double radial = std::sqrt(a * a / 4 + k * k / 2 * py2);
  EXPECT_NEAR(w->tangential_rms_m_per_s2, tangential, 1e-12 * tangential);
  EXPECT_NEAR(w->radial_rms_m_per_s2, radial, 1e-12 * radial);
}

TEST(WallGamma, deforming_walls_add_each_vertexs_elastic_acceleration) {
  auto d = tube_damper();
  const auto& walls = d->engine().walls();
  const std::size_t nv = walls.vertices_m.size();
  const double b = 2.0, c = 0.5, f = 30, f2 = 20;
  for (int i = 0; i < 6400; ++i) {
    const double t = t_of(i);
    const coupling::GearMotion g = turning(t);
    Eigen::VectorXd a(3 * nv);
    for (std::size_t k = 0; k < nv; ++k) {
      const double phi = std::atan2(walls.vertices_m[k].y(), walls.vertices_m[k].x() - kRc);
      const double s = b * std::cos(2 * phi) * std::sin(2 * pi * f * t);
      a.segment<3>(3 * k) = Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), c * std::sin(2 * pi * f2 * t));
    }
    d->sample_wall_acceleration(g, &a);
  }
  const auto w = d->wall_gamma();
  ASSERT_TRUE(w);
  EXPECT_NEAR(w->radial_rms_m_per_s2, b / (2 * std::sqrt(2.0)), 1e-12);
  EXPECT_NEAR(w->tangential_rms_m_per_s2, b / (2 * std::sqrt(2.0)), 1e-12);
  EXPECT_NEAR(w->axial_rms_m_per_s2, c / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(w->axial_peak_m_per_s2, c, 1e-12);  // sin 2 pi f2 t = 1 at t = 0.0125 s, on the grid
  EXPECT_NEAR(w->gamma_axial_rms(), c / std::sqrt(2.0) / kField, 1e-14);
  Eigen::VectorXd wrong(3 * nv - 3);
  EXPECT_THROW(d->sample_wall_acceleration(coupling::GearMotion{}, &wrong), std::invalid_argument);
}

TEST(WallGamma, no_field_no_ratio_and_no_samples_no_result) {
  // 30 rpm: omega_n^2 r_c = 0.987 m/s^2 < g: gravity lifts the bed off the wall once per turn.
  auto d = tube_damper(30);
  EXPECT_FALSE(d->wall_gamma());
  d->sample_wall_acceleration(coupling::GearMotion{});
  const auto w = d->wall_gamma();
  ASSERT_TRUE(w);
  EXPECT_LT(w->field_m_per_s2, 0.0);
  EXPECT_TRUE(std::isnan(w->gamma_radial_rms()));
  EXPECT_TRUE(std::isnan(w->gamma_tangential_peak()));
}
