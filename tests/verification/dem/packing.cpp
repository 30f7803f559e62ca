// Filling: N_full from a pour (spheres dropped under gravity into the cavity, settled);
// the packing fraction of the poured monodisperse bed must lie in the random-packing range.
//
// Reference: frictional monodisperse spheres poured under gravity pack between random loose
// (~0.55, Onoda & Liniger 1990) and random close packing (~0.64, Scott & Kilgour 1969); an
// ordered (crystalline) bed would exceed 0.64, an unsettled one would fall below 0.55. The
// fraction is measured in the bed core, 1.5 diameters from wall, floor and surface, where
// the wall layering of a narrow cylinder (8 diameters across here) has decayed, on a
// 40^3 point grid (sampling error ~0.3 %).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "sim/dem/scenario.hpp"
#include "tests/verification/dem/dem_setup.hpp"

namespace pdrig::test::dem {
namespace {

TEST(DemPacking, poured_bed_lies_in_the_random_packing_range_and_gives_n_full) {
  const double r = 1e-3, rc = 0.008, len = 0.016;
  const PourResult p = pour_cylinder(rig_materials(0.5, 0.3, 0.0), 0, 1, rc, len, r, 7, 0.3);
  const double v_cav = std::numbers::pi * rc * rc * len, v_p = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double brim_fraction = p.n_full * v_p / v_cav;
  std::printf("pour: N_full %lld (%.3f of the cavity by count), core packing fraction %.4f\n", p.n_full, brim_fraction,
              p.core_packing_fraction);
  EXPECT_GT(p.core_packing_fraction, 0.55);
  EXPECT_LT(p.core_packing_fraction, 0.645);
  // Whole cavity, wall layers included: lower than the core, still a dense packing.
  EXPECT_GT(brim_fraction, 0.45);
  EXPECT_LT(brim_fraction, 0.645);
  // Deterministic per seed.
  const PourResult q = pour_cylinder(rig_materials(0.5, 0.3, 0.0), 0, 1, rc, len, r, 7, 0.3);
  EXPECT_EQ(q.n_full, p.n_full);
}

}  // namespace
}  // namespace pdrig::test::dem
