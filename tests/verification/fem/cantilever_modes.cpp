// Cantilever (clamped at x = 0) steel beam, square section b x b, L / b = 50, Tet10 box meshes.
// Closed forms:
//   bending (Euler-Bernoulli): w_n = (beta_n L)^2 sqrt(E I / (rho A L^4)),
//     beta_n L = 1.875104, 4.694091 (I = b^4 / 12);
//   torsion (Saint-Venant): w_1 = (pi / 2L) sqrt(G J / (rho I_p)), I_p = b^4 / 6,
//     J = (b^4 / 3) (1 - 192 / pi^5 sum_{n odd} tanh(n pi / 2) / n^5) (Timoshenko & Goodier).
// Tolerances: the 3-D solid differs from the beam theories by shear and rotary inertia
// (Timoshenko correction ~ (beta_n b)^2 / 12 (1 + E / (k G)) / 2: 0.04 % for mode 1, 0.25 % for
// mode 2 at L / b = 50) and by the clamp restraining warping and Poisson contraction
// (~b / L); 0.5 % covers both with the finest mesh's discretisation error (< 0.1 %).
// Mesh convergence: cross-section cells n = 1, 2, 4 (and 20 n along the length); observed
// order log2((f1 - f2) / (f2 - f4)) of the first bending frequency. For a smooth solution
// Tet10 eigenvalues converge as h^(2p) = h^4: checked on the free-free beam (E-B:
// beta_1 L = 4.730041), within +-1 since three coarse meshes are not fully asymptotic. The
// clamped face has edge singularities (Poisson contraction held at the clamp), which cap the
// order near 2 (Strang & Fix, ch. 8); there the check is 2 +- 0.5.
#include <cmath>

#include <gtest/gtest.h>

#include "sim/fem/assembly.hpp"
#include "sim/fem/modal.hpp"

namespace pdrig::sim::fem {
namespace {

constexpr double kL = 1.0, kB = 0.02, kE = 2.06e11, kNu = 0.3, kRho = 7850;

struct BeamModes {
  double bending1, bending2, torsion1;
};

BeamModes solve(int n, bool clamped) {
  const Mesh mesh = make_box_mesh(kL, kB, kB, 20 * n, n, n, ElementType::tet10);
  const auto sys = assemble(mesh, {kE, kNu, kRho},
                            DofMap::fix_nodes(mesh.node_count(), clamped ? mesh.node_set("x0") : std::vector<int>{}));
  ModalOptions opt;
  opt.modes = 10;
  opt.reference_point_m = Eigen::Vector3d(0, kB / 2, kB / 2);
  const ModalResult r = solve_modes(sys, mesh, opt);
  if (!clamped) {  // six rigid modes (~0 Hz), then the first bending pair
    EXPECT_LT(r.frequencies_hz[5], 1e-3 * r.frequencies_hz[6]);
    return {0.5 * (r.frequencies_hz[6] + r.frequencies_hz[7]), 0, 0};
  }
  // Bending pairs (y and z) come first: modes 1-2, 3-4; torsion is the mode with the
  // largest effective rotational mass about the beam axis.
  Eigen::Index t;
  r.effective_mass.col(3).maxCoeff(&t);
  return {0.5 * (r.frequencies_hz[0] + r.frequencies_hz[1]), 0.5 * (r.frequencies_hz[2] + r.frequencies_hz[3]),
          r.frequencies_hz[t]};
}

double torsion_constant_square(double b) {
  double s = 0;
  for (int n = 1; n < 200; n += 2) s += std::tanh(n * M_PI / 2) / std::pow(n, 5);
  return b * b * b * b / 3 * (1 - 192 / std::pow(M_PI, 5) * s);
}

TEST(CantileverModes, clamped_bending_and_torsion_match_beam_theory_and_converge) {
  const double a = kB * kB, i = std::pow(kB, 4) / 12;
  auto bending = [&](double bl) { return bl * bl * std::sqrt(kE * i / (kRho * a * std::pow(kL, 4))) / (2 * M_PI); };
  const double g = kE / (2 * (1 + kNu));
  const double torsion = M_PI / (2 * kL) * std::sqrt(g * torsion_constant_square(kB) / (kRho * std::pow(kB, 4) / 6)) / (2 * M_PI);
  const BeamModes m1 = solve(1, true), m2 = solve(2, true), m4 = solve(4, true);
  std::printf("bending 1: %.4f %.4f %.4f Hz (E-B %.4f); bending 2: %.4f (E-B %.4f); torsion: %.3f (St-V %.3f)\n",
              m1.bending1, m2.bending1, m4.bending1, bending(1.875104), m4.bending2, bending(4.694091), m4.torsion1,
              torsion);
  EXPECT_NEAR(m4.bending1, bending(1.875104), 5e-3 * bending(1.875104));
  EXPECT_NEAR(m4.bending2, bending(4.694091), 5e-3 * bending(4.694091));
  EXPECT_NEAR(m4.torsion1, torsion, 5e-3 * torsion);
  // Conforming elements with consistent mass converge from above.
  EXPECT_GT(m1.bending1, m2.bending1);
  EXPECT_GT(m2.bending1, m4.bending1);
  const double order = std::log2((m1.bending1 - m2.bending1) / (m2.bending1 - m4.bending1));
  std::printf("observed convergence order of bending mode 1: %.2f\n", order);
  EXPECT_NEAR(order, 2.0, 0.5);
}

TEST(CantileverModes, free_free_bending_converges_with_order_four) {
  const double a = kB * kB, i = std::pow(kB, 4) / 12;
  const double eb = 4.730041 * 4.730041 * std::sqrt(kE * i / (kRho * a * std::pow(kL, 4))) / (2 * M_PI);
  const double f1 = solve(1, false).bending1, f2 = solve(2, false).bending1, f4 = solve(4, false).bending1;
  const double order = std::log2((f1 - f2) / (f2 - f4));
  std::printf("free-free bending 1: %.4f %.4f %.4f Hz (E-B %.4f), observed order %.2f\n", f1, f2, f4, eb, order);
  EXPECT_NEAR(f4, eb, 5e-3 * eb);
  EXPECT_NEAR(order, 4.0, 1.0);
}

}  // namespace
}  // namespace pdrig::sim::fem
