// Thin steel annular plate, clamped at the inner edge (r = b) and free at the outer (r = a),
// b / a = 0.2 (the gear's bore-to-rim ratio), a = 0.1 m, h = 2 mm, against the exact
// Kirchhoff solution: omega = lambda^2 / a^2 sqrt(D / (rho h)), D = E h^3 / (12 (1 - nu^2)),
// lambda^2 the roots of the Bessel-function frequency determinant (Leissa, Vibration of
// Plates, NASA SP-160, 1969, sec. 2.2: annular plates, inner edge clamped, outer free),
// computed by tests/oracle/fem_annular_plate.py (scipy), which first checks itself against
// the solid clamped plate's lambda^2 = 10.2158 and against a Rayleigh-Ritz solution.
// Lowest modes: n = 1 (pair), n = 0, n = 2 (pair), n = 3 (pair) nodal diameters.
// Mesh: Gmsh, Tet10, two layers through the thickness, in-plane size s at the rim and s / 4
// at the clamp (the clamped edge has a 3-D corner singularity), s = 20, 14, 10 mm.
// Tolerance 0.5 % on the finest mesh and on its Richardson extrapolation: the 3-D solid is
// not a Kirchhoff plate. Shear deformation and rotary inertia (Mindlin, first order) lower
// the frequencies by (lambda h / a)^2 / 24 (1 + 2 / (kappa (1 - nu))) = 0.19 lambda^2 (h/a)^2
// (kappa = pi^2 / 12): 0.04 % (n = 0, 1), 0.05 % (n = 2), 0.09 % (n = 3). The 3-D clamp
// (root compliance and the Poisson contraction it holds) shifts them by O(h / (a - b))
// = 2.5 % times the share of strain energy within about a thickness of the clamp, a few
// tenths of a percent for the clamp-dominated n = 0, 1 modes. Discretisation on the finest
// mesh is <= 0.3 % (finest minus extrapolated), of opposite sign to the thickness effects.
// Convergence: every frequency decreases with refinement (conforming
// elements, consistent mass). The observed order lies between the limit the clamp's edge
// singularity sets (about 1.5; cf. cantilever_modes.cpp) and Tet10's h^4 for smooth modes
// (the n = 3 modes, far from the clamp, come closest); accepted 1 to 4.5, since three
// unstructured meshes give noisy orders.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sim/fem/assembly.hpp"
#include "sim/fem/modal.hpp"
#include "sim/fem/plate_mesh.hpp"
#include "tests/support/temp_dir.hpp"

namespace pdrig::sim::fem {
namespace {

constexpr double kA = 0.1, kB = 0.02, kH = 0.002, kE = 2.06e11, kNu = 0.3, kRho = 7850;

// Kirchhoff lambda^2 of the lowest modes, each repeated by its multiplicity (2 for n >= 1).
std::vector<double> kirchhoff_lambda2(double* solid_clamped) {
  const std::string cmd = std::string(PDRIG_PYTHON) + " " + PDRIG_SOURCE_DIR +
                          "/tests/oracle/fem_annular_plate.py --ratio 0.2 --nu 0.3 --inner clamped --outer free"
                          " --n-max 3 --roots 1 --lambda-max 5";
  int rc = 0;
  const std::string out = test::run_command(cmd, &rc);
  EXPECT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  *solid_clamped = j["solid_clamped_lambda2"].get<double>();
  std::vector<double> l2;
  for (const auto& m : j["modes"]) {
    l2.push_back(m["lambda2"].get<double>());
    if (m["n"].get<int>() > 0) l2.push_back(m["lambda2"].get<double>());
  }
  std::sort(l2.begin(), l2.end());
  return l2;
}

struct PlateRun {
  std::size_t dofs;
  std::vector<double> lambda2;
};

PlateRun solve(double size_m) {
  const Mesh mesh = make_annular_plate_mesh({kB, kA, kH, size_m, size_m / 4, 2, ElementType::tet10});
  const auto sys = assemble(mesh, {kE, kNu, kRho}, DofMap::fix_nodes(mesh.node_count(), mesh.node_set("inner")));
  ModalOptions opt;
  opt.modes = 7;
  const ModalResult r = solve_modes(sys, mesh, opt);
  const double d = kE * kH * kH * kH / (12 * (1 - kNu * kNu));
  const double hz_per_lambda2 = std::sqrt(d / (kRho * kH)) / (kA * kA) / (2 * M_PI);
  PlateRun run{sys.dofs.free_count(), {}};
  for (int i = 0; i < opt.modes; ++i) run.lambda2.push_back(r.frequencies_hz[i] / hz_per_lambda2);
  return run;
}

TEST(AnnularPlateModes, clamped_free_plate_matches_kirchhoff_and_converges) {
  double solid = 0;
  const auto exact = kirchhoff_lambda2(&solid);
  EXPECT_NEAR(solid, 10.2158, 1e-4);  // the oracle's own anchor, solid clamped plate
  ASSERT_EQ(exact.size(), 7u);
  const PlateRun r1 = solve(0.020), r2 = solve(0.014), r3 = solve(0.010);
  // Mesh ratio from the DOF counts (quasi-2-D meshes: DOF ~ size^-2).
  const double q12 = std::sqrt(double(r2.dofs) / r1.dofs), q23 = std::sqrt(double(r3.dofs) / r2.dofs);
  for (std::size_t i = 0; i < exact.size(); ++i) {
    const double f1 = r1.lambda2[i], f2 = r2.lambda2[i], f3 = r3.lambda2[i];
    EXPECT_GT(f1, f2) << "mode " << i + 1;
    EXPECT_GT(f2, f3) << "mode " << i + 1;
    // Order p from (f1 - f2) / (f2 - f3) = q23^p (q12^p - 1) / (q23^p - 1), solved by bisection.
    const double ratio = (f1 - f2) / (f2 - f3);
    double lo = 0.1, hi = 8;
    for (int it = 0; it < 100; ++it) {
      const double p = 0.5 * (lo + hi);
      (std::pow(q23, p) * (std::pow(q12, p) - 1) / (std::pow(q23, p) - 1) < ratio ? lo : hi) = p;
    }
    const double p = 0.5 * (lo + hi);
    const double extrapolated = f3 - (f2 - f3) / (std::pow(q23, p) - 1);
    std::printf("mode %zu: lambda^2 FE %.5f %.5f %.5f (DOF %zu %zu %zu), order %.2f, extrapolated %.5f, "
                "Kirchhoff %.5f: finest %+.3f %%, extrapolated %+.3f %%\n",
                i + 1, f1, f2, f3, r1.dofs, r2.dofs, r3.dofs, p, extrapolated, exact[i],
                100 * (f3 / exact[i] - 1), 100 * (extrapolated / exact[i] - 1));
    EXPECT_NEAR(f3, exact[i], 5e-3 * exact[i]) << "mode " << i + 1;
    EXPECT_NEAR(extrapolated, exact[i], 5e-3 * exact[i]) << "mode " << i + 1;
    EXPECT_GT(p, 1.0) << "mode " << i + 1;
    EXPECT_LT(p, 4.5) << "mode " << i + 1;
  }
  // Pairs n = 1, 2, 3 are degenerate in the exact solution; the unstructured mesh splits them
  // by much less than the discretisation error.
  for (int i : {0, 3, 5}) EXPECT_NEAR(r3.lambda2[i], r3.lambda2[i + 1], 1e-3 * r3.lambda2[i]) << "pair " << i + 1;
}

}  // namespace
}  // namespace pdrig::sim::fem
