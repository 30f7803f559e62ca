#include <gtest/gtest.h>

#include <cmath>

#include "sim/gear/mesh_stiffness.hpp"

using namespace pdrig::sim::gear;

TEST(MeshStiffness, rectangular_wave_keeps_the_mean) {
  MeshStiffness k = MeshStiffness::rectangular(3e8, 1.6, 1.8);
  // Average over one cycle, sampled finely: (2 - eps) k_s + (eps - 1) k_d = k_mean.
  const int n = 100000;
  double sum = 0;
  for (int i = 0; i < n; ++i) sum += k.at_phase((i + 0.5) / n);
  EXPECT_NEAR(sum / n, 3e8, 3e8 * 1e-4);
  EXPECT_NEAR(k.double_n_per_m() / k.single_n_per_m(), 1.8, 1e-12);
  EXPECT_DOUBLE_EQ(k.at_phase(0.1), k.double_n_per_m());
  EXPECT_DOUBLE_EQ(k.at_phase(0.7), k.single_n_per_m());
}

// ISO 6336-1 method B for z1 = 30, z2 = 90, no shift: q' = 0.04723 + 0.15551/30 +
// 0.25791/90 = 0.05527933 mm um/N, c'_th = 18.08995, c' = 0.8 c'_th = 14.47196 N/(mm um).
TEST(MeshStiffness, iso6336_single_tooth_stiffness_by_hand) {
  GearPairGeometry g;
  g.module_m = 3e-3;
  g.driver_teeth = 30;
  g.driven_teeth = 90;
  g.pressure_angle_rad = 20 * M_PI / 180;
  g.face_width_m = 0.02;
  MeshStiffness k = MeshStiffness::iso6336(g);
  EXPECT_NEAR(k.single_n_per_m(), 14.47196e9 * 0.02, 14.47196e9 * 0.02 * 1e-6);
  EXPECT_NEAR(k.mean_n_per_m(), k.single_n_per_m() * (0.75 * g.contact_ratio() + 0.25), 1.0);
  EXPECT_NEAR(k.double_n_per_m() / k.single_n_per_m(), 1.75, 1e-9);
}

TEST(MeshStiffness, dead_zone_and_transmission_error) {
  EXPECT_DOUBLE_EQ(dead_zone(3e-6, 1e-6), 2e-6);
  EXPECT_DOUBLE_EQ(dead_zone(-3e-6, 1e-6), -2e-6);
  EXPECT_DOUBLE_EQ(dead_zone(0.5e-6, 1e-6), 0.0);
  std::vector<TransmissionErrorHarmonic> h{{1, 2e-6, 0.0}, {2, 1e-6, M_PI / 2}};
  // t = 1/(4 f): sin(pi/2) = 1 and sin(pi + pi/2) = -1.
  EXPECT_NEAR(transmission_error_m(h, 100, 1.0 / 400), 2e-6 - 1e-6, 1e-18);
  // Rate by central difference.
  const double dt = 1e-9, t = 0.0013;
  EXPECT_NEAR(transmission_error_rate_m_per_s(h, 100, t),
              (transmission_error_m(h, 100, t + dt) - transmission_error_m(h, 100, t - dt)) / (2 * dt), 1e-9);
}
