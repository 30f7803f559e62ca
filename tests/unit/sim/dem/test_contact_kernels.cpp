// Kernels and laws against hand-computed values; registry and parameter validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>

#include "sim/dem/contact/hertz_mindlin.hpp"
#include "sim/dem/contact/kernels.hpp"
#include "sim/dem/contact/tangential.hpp"
#include "tests/verification/dem/dem_setup.hpp"

namespace pdrig::test::dem {
namespace {

TEST(DemKernels, effective_values_follow_the_definitions) {
  EXPECT_DOUBLE_EQ(effective_youngs_modulus_pa(2e11, 0.3, 2e11, 0.3), 1.0 / (2 * 0.91 / 2e11));
  EXPECT_DOUBLE_EQ(effective_shear_modulus_pa(2e11, 0.3, 2e11, 0.3), 1.0 / (2 * 2 * 1.7 * 1.3 / 2e11));
  EXPECT_DOUBLE_EQ(effective_radius_m(1e-3, 1e-3), 0.5e-3);
  EXPECT_DOUBLE_EQ(effective_radius_m(1e-3, 0), 1e-3);  // wall
  EXPECT_DOUBLE_EQ(effective_mass_kg(1.0 / 2, 0), 2.0);
}

TEST(DemKernels, hertz_force_energy_and_stiffness_are_consistent) {
  const double e = 1e11, r = 1e-3, d = 1e-6;
  EXPECT_DOUBLE_EQ(hertz_normal_force_n(e, r, d), 4.0 / 3.0 * e * std::sqrt(r) * std::pow(d, 1.5));
  EXPECT_EQ(hertz_normal_force_n(e, r, -1e-9), 0.0);
  // dF/dd = S_n, dU/dd = F (central differences).
  const double h = 1e-12;
  EXPECT_NEAR((hertz_normal_force_n(e, r, d + h) - hertz_normal_force_n(e, r, d - h)) / (2 * h),
              hertz_normal_stiffness_n_per_m(e, r, d), 1e-6 * hertz_normal_stiffness_n_per_m(e, r, d));
  EXPECT_NEAR((hertz_elastic_energy_j(e, r, d + h) - hertz_elastic_energy_j(e, r, d - h)) / (2 * h),
              hertz_normal_force_n(e, r, d), 1e-6 * hertz_normal_force_n(e, r, d));
}

TEST(DemKernels, beta_and_linear_damping_give_the_restitution_of_the_linear_oscillator) {
  EXPECT_DOUBLE_EQ(damping_beta(1.0), 0.0);
  for (double e : {0.1, 0.5, 0.9}) {
    const double zeta = -damping_beta(e);
    EXPECT_NEAR(std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta)), e, 1e-14);
    EXPECT_NEAR(linear_damping_n_s_per_m(damping_beta(e), 4.0, 1.0), 2 * zeta * 2.0, 1e-14);
  }
}

TEST(DemKernels, linear_stiffness_gives_the_hertz_maximum_overlap_at_the_reference_speed) {
  const double e = 6e10, r = 1e-3, m = 8e-5, v = 2.0;
  const double k = hertz_equivalent_linear_stiffness_n_per_m(e, r, m, v);
  // Linear oscillator: 1/2 m v^2 = 1/2 k d^2, so d_max = v sqrt(m/k); Hertz:
  // d_max = (15 m v^2 / (16 E* sqrt(R*)))^(2/5) (Johnson eq. 11.23), written out here. The
  // two are equal by construction, so the ratio is 1 up to round-off: a few ulp from pow and
  // sqrt (1e-15 relative); 1e-14 allows ten times that, and any error in a constant of the
  // formula (16/15, an exponent) moves the ratio by per cents: dropping the 15/16 of the
  // Hertz overlap gives 0.9745, which fails here and passed the 4 % allowed before.
  const double hertz_d_max = std::pow(15 * m * v * v / (16 * e * std::sqrt(r)), 0.4);
  EXPECT_NEAR(v * std::sqrt(m / k) / hertz_d_max, 1.0, 1e-14);
  EXPECT_NEAR(hertz_max_overlap_m(e, r, m, v) / hertz_d_max, 1.0, 1e-14);
}

TEST(DemContactLaws, hertz_mindlin_caps_the_tangential_force_at_coulomb) {
  MaterialTable t = rig_materials(0.5, 0.3, 0.0);
  auto hm = law("hertz_mindlin");
  ContactGeometry g;
  g.normal = Vec3::UnitZ();
  g.overlap_m = 1e-6;
  g.v_rel_m_per_s = Vec3(5.0, 0, 0);  // fast sliding
  g.omega_rel_rad_per_s = Vec3::Zero();
  g.r_star_m = 1e-3;
  g.m_star_kg = 8e-5;
  g.pair = &t.pair(0, 0);
  ContactHistory h;
  ContactForce f{};
  for (int s = 0; s < 100; ++s) f = hm->evaluate(g, h, 1e-7);
  const double fn = f.force_n.z();
  EXPECT_NEAR(std::hypot(f.force_n.x(), f.force_n.y()), 0.3 * std::abs(fn), 1e-12 * std::abs(fn));
  EXPECT_LT(f.force_n.x(), 0.0);  // opposes the sliding
  EXPECT_GT(f.dissipated_friction_j, 0.0);
}

// A law's batch evaluation (the engine's particle pairs) against its scalar evaluate() on
// the same geometry, derived here as the engine's contact convention defines it: the same
// bits for every contact (new and old springs, springs out of the tangent plane, stick and
// Coulomb slip, with and without rolling resistance). For Hertz-Mindlin that is the
// vectorised kernel (dispatched per CPU), for other laws the interface's generic loop.
// Both are built without FMA contraction (-ffp-contract=off, here and in the library).
// `batch` evaluates the batch (default: the law's evaluate_batch); `n` contacts (a batch
// not filled to a whole number of vectors tests the last vector's spare lanes), with
// `rolling` the rolling part on.
using BatchEval = std::function<void(ContactBatch&, double)>;
void expect_batch_has_the_bits_of_evaluate(const ContactLaw& cl, BatchEval batch = {},
                                           int n = ContactBatch::kCap, bool rolling = true) {
  MaterialTable with_rolling = rig_materials(0.5, 0.3, rolling ? 0.02 : 0.0), plain = rig_materials(0.7, 0.2, 0.0);
  const PairConstants* pcs[2] = {&with_rolling.pair(0, 0), &plain.pair(0, 1)};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  const double dt = 2.66e-7;
  ContactBatch b;
  b.n = n;
  b.any_rolling = rolling;
  std::vector<ContactGeometry> geo(b.n);
  std::vector<ContactHistory> hist(b.n);
  std::vector<double> a_i(b.n), a_j(b.n);
  int slips = 0, fresh = 0;
  for (int k = 0; k < b.n; ++k) {
    const double ri = 1e-3 * (0.5 + pos(rng)), rj = 1e-3 * (0.5 + pos(rng));
    const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized() * ((ri + rj) * (1.0 - 1e-3 * pos(rng)));
    const double mi = 19350.0 * 4.0 / 3.0 * std::numbers::pi * ri * ri * ri, mj = 2810.0 * 4.0 / 3.0 * std::numbers::pi * rj * rj * rj;
    const double vscale = k % 3 == 0 ? 5.0 : 0.01;  // fast sliding or slow rolling
    const Vec3 vi = vscale * Vec3(u(rng), u(rng), u(rng)), vj = vscale * Vec3(u(rng), u(rng), u(rng));
    const Vec3 wi = 100.0 * Vec3(u(rng), u(rng), u(rng)), wj = 100.0 * Vec3(u(rng), u(rng), u(rng));
    ContactHistory h;
    if (k % 4 != 0) {  // an old spring, partly out of the new tangent plane
      h.tangential_m = 1e-7 * Vec3(u(rng), u(rng), u(rng));
      h.tangential_energy_j = 1e-9 * pos(rng);
    } else {
      ++fresh;
    }
    const PairConstants& pc = *pcs[k % 2];
    b.dx[k] = d.x(); b.dy[k] = d.y(); b.dz[k] = d.z(); b.dist2[k] = d.x() * d.x() + d.y() * d.y() + d.z() * d.z();
    b.ri[k] = ri; b.rj[k] = rj; b.inv_mi[k] = 1.0 / mi; b.inv_mj[k] = 1.0 / mj;
    b.vix[k] = vi.x(); b.viy[k] = vi.y(); b.viz[k] = vi.z(); b.vjx[k] = vj.x(); b.vjy[k] = vj.y(); b.vjz[k] = vj.z();
    b.wix[k] = wi.x(); b.wiy[k] = wi.y(); b.wiz[k] = wi.z(); b.wjx[k] = wj.x(); b.wjy[k] = wj.y(); b.wjz[k] = wj.z();
    b.hx[k] = h.tangential_m.x(); b.hy[k] = h.tangential_m.y(); b.hz[k] = h.tangential_m.z(); b.he[k] = h.tangential_energy_j;
    b.set_constants(k, pc);
    // The geometry by the convention of contact_law.hpp: n = d/|d|, contact point -a_i n
    // from i and +a_j n from j, v_rel the contact-point velocity of i relative to j.
    const double dist = std::sqrt(b.dist2[k]);
    ContactGeometry& g = geo[k];
    const double inv = 1.0 / dist;
    g.normal = Vec3(inv * d.x(), inv * d.y(), inv * d.z());
    g.overlap_m = (ri + rj) - dist;
    a_i[k] = ri - 0.5 * g.overlap_m;
    a_j[k] = rj - 0.5 * g.overlap_m;
    g.v_rel_m_per_s = (vi - a_i[k] * wi.cross(g.normal)) - (vj + a_j[k] * wj.cross(g.normal));
    g.omega_rel_rad_per_s = wi - wj;
    g.r_star_m = ri * rj / (ri + rj);
    g.m_star_kg = 1.0 / (1.0 / mi + 1.0 / mj);
    g.pair = &pc;
    hist[k] = h;
  }
  if (batch)
    batch(b, dt);
  else
    cl.evaluate_batch(b, dt);
  for (int k = 0; k < b.n; ++k) {
    const ContactForce f = cl.evaluate(geo[k], hist[k], dt);
    const double fn = f.force_n.dot(geo[k].normal);
    slips += (f.force_n - fn * geo[k].normal).norm() >= (1.0 - 1e-12) * pcs[k % 2]->sliding_friction * std::abs(f.normal_force_n);
    const Vec3 nxf = geo[k].normal.cross(f.force_n);
    const Vec3 ti = -a_i[k] * nxf + f.rolling_torque_nm, tj = -a_j[k] * nxf - f.rolling_torque_nm;
    SCOPED_TRACE(k);
    EXPECT_EQ(b.fx[k], f.force_n.x()); EXPECT_EQ(b.fy[k], f.force_n.y()); EXPECT_EQ(b.fz[k], f.force_n.z());
    EXPECT_EQ(b.tix[k], ti.x()); EXPECT_EQ(b.tiy[k], ti.y()); EXPECT_EQ(b.tiz[k], ti.z());
    EXPECT_EQ(b.tjx[k], tj.x()); EXPECT_EQ(b.tjy[k], tj.y()); EXPECT_EQ(b.tjz[k], tj.z());
    EXPECT_EQ(b.hx[k], hist[k].tangential_m.x()); EXPECT_EQ(b.hy[k], hist[k].tangential_m.y());
    EXPECT_EQ(b.hz[k], hist[k].tangential_m.z()); EXPECT_EQ(b.he[k], hist[k].tangential_energy_j);
    EXPECT_EQ(b.e_el[k], f.elastic_energy_j);
    EXPECT_EQ(b.d_n[k], f.dissipated_normal_j);
    EXPECT_EQ(b.d_f[k], f.dissipated_friction_j);
    if (rolling) {  // the rolling torque alone (the engine's rolling book); written only then
      EXPECT_EQ(b.rx[k], f.rolling_torque_nm.x()); EXPECT_EQ(b.ry[k], f.rolling_torque_nm.y());
      EXPECT_EQ(b.rz[k], f.rolling_torque_nm.z());
    }
  }
  EXPECT_GT(slips, 5);             // both branches of the Coulomb test are exercised
  EXPECT_LT(slips, b.n - 5);
  EXPECT_GT(fresh, 5);
}

// Every implementation of the batched kernel this CPU runs (reference loop, AVX2, AVX-512:
// hertz_mindlin.hpp, HmTarget), with and without the rolling part, in full batches and in
// one whose last vector is partly filled (61 = 7 x 8 + 5 contacts): each contact the bits
// of the scalar law. A target this CPU lacks is reported, not run.
TEST(DemContactLaws, every_simd_target_of_the_batched_kernel_has_the_bits_of_the_scalar_law) {
  const auto hm = law("hertz_mindlin");
  for (HmTarget t : {HmTarget::reference, HmTarget::avx2, HmTarget::avx512}) {
    SCOPED_TRACE(hm_target_name(t));
    if (!hm_target_supported(t)) {
      std::printf("%s %s: not tested\n", hm_target_built(t) ? "this CPU lacks" : "this build has no", hm_target_name(t));
      continue;
    }
    const BatchEval run = [t](ContactBatch& b, double dt) { hertz_mindlin_batch(b, dt, t); };
    for (int n : {ContactBatch::kCap, 61})
      for (bool rolling : {true, false}) expect_batch_has_the_bits_of_evaluate(*hm, run, n, rolling);
  }
  std::printf("the law chooses %s on this CPU\n", hm_target_name(hm_target_chosen()));
}

TEST(DemContactLaws, batched_hertz_mindlin_has_the_bits_of_the_scalar_law) {
  expect_batch_has_the_bits_of_evaluate(*law("hertz_mindlin"));
}

TEST(DemContactLaws, generic_batch_of_the_linear_law_has_the_bits_of_its_evaluate) {
  expect_batch_has_the_bits_of_evaluate(*law("linear_spring_dashpot", {{"reference_velocity_m_per_s", 1.0}}));
}

// The linear law shares the tangential law with Hertz-Mindlin (tangential.hpp): with the
// same normal force, stiffness and damping both give the same tangential force and spring.
TEST(DemContactLaws, tangential_law_is_one_definition_for_every_model) {
  MaterialTable t = rig_materials(0.5, 0.3, 0.02);
  ContactGeometry g;
  g.normal = Vec3(0.6, 0.0, 0.8);
  g.overlap_m = 1e-6;
  g.v_rel_m_per_s = Vec3(0.3, -0.2, 0.1);
  g.omega_rel_rad_per_s = Vec3(5, 0, -3);
  g.r_star_m = 5e-4;
  g.m_star_kg = 4e-5;
  g.pair = &t.pair(0, 0);
  const PairConstants& p = *g.pair;
  const double dt = 1e-7;
  ContactHistory h_hm{Vec3(1e-8, 2e-8, -1e-8), 1e-10}, h_ts = h_hm;
  const ContactForce hm = law("hertz_mindlin")->evaluate(g, h_hm, dt);
  // Hertz-Mindlin's normal force, stiffness and damping by docs/model.md section 3.
  const double v_n = g.v_rel_m_per_s.dot(g.normal);
  const double s_n = 2 * p.e_star_pa * std::sqrt(g.r_star_m * g.overlap_m);
  const double s_t = 8 * p.g_star_pa * std::sqrt(g.r_star_m * g.overlap_m);
  const double c_n = -2 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(s_n * g.m_star_kg);
  const double c_t = -2 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(s_t * g.m_star_kg);
  const ContactForce ts = tangential_and_rolling(g, h_ts, dt, hm.normal_force_n, v_n, s_t, c_t);
  EXPECT_NEAR(hm.normal_force_n, 2.0 / 3.0 * s_n * g.overlap_m - c_n * v_n, 1e-12 * std::abs(hm.normal_force_n));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(ts.force_n[k], hm.force_n[k], 1e-12 * hm.force_n.norm());
    EXPECT_NEAR(h_ts.tangential_m[k], h_hm.tangential_m[k], 1e-12 * h_hm.tangential_m.norm());
    EXPECT_EQ(ts.rolling_torque_nm[k], hm.rolling_torque_nm[k]);
  }
  EXPECT_NEAR(ts.dissipated_friction_j, hm.dissipated_friction_j, 1e-12 * std::abs(hm.dissipated_friction_j) + 1e-30);
}

TEST(DemContactLaws, rolling_resistance_is_a_constant_torque_against_relative_spin) {
  MaterialTable t = rig_materials(0.5, 0.3, 0.02);
  auto hm = law("hertz_mindlin");
  ContactGeometry g;
  g.normal = Vec3::UnitZ();
  g.overlap_m = 1e-6;
  g.v_rel_m_per_s = Vec3::Zero();
  g.r_star_m = 1e-3;
  g.m_star_kg = 8e-5;
  g.pair = &t.pair(0, 0);
  for (double w : {0.1, 10.0}) {
    g.omega_rel_rad_per_s = Vec3(0, w, 0);
    ContactHistory h;
    const ContactForce f = hm->evaluate(g, h, 1e-7);
    EXPECT_NEAR(f.rolling_torque_nm.y(), -0.02 * 1e-3 * std::abs(f.normal_force_n), 1e-18);
  }
}

TEST(DemContactLaws, registry_builds_by_name_and_rejects_unknown_names_and_bad_parameters) {
  EXPECT_EQ(law("hertz_mindlin")->name(), "hertz_mindlin");
  EXPECT_EQ(law("linear_spring_dashpot", {{"reference_velocity_m_per_s", 1.0}})->name(), "linear_spring_dashpot");
  try {
    law("hooke");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hertz_mindlin"), std::string::npos);
  }
  EXPECT_THROW(law("linear_spring_dashpot", {{"reference_velocity_m_per_s", -1.0}}), config::ConfigError);
  EXPECT_THROW(law("hertz_mindlin", {{"typo", 1.0}}), config::ConfigError);
}

TEST(DemMaterials, invalid_values_are_rejected_with_the_key) {
  MaterialTable t;
  try {
    t.add({"w", -1, 0.3, 1000}, "materials[0]");
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(), "materials[0].youngs_modulus_pa = -1.0: must be > 0");
  }
  t.add(tungsten());
  EXPECT_THROW(t.set_pair(0, 0, {1.5, 0.3, 0}), config::ConfigError);
  EXPECT_THROW((void)t.pair(0, 0), config::ConfigError);  // not set yet
}

TEST(DemMaterials, rayleigh_time_of_2mm_tungsten_is_1p33_us) {
  // T_R = pi R / v_R, the time a Rayleigh wave takes over half the sphere, with the
  // Rayleigh speed v_R = (0.1631 nu + 0.8766) sqrt(G / rho), G = E / (2 (1 + nu)) (the usual
  // DEM time-step estimate; Li, Xu & Thornton, Powder Technol. 160, 2005), written out for
  // 2 mm tungsten: 1.3319e-6 s, and
  // sqrt(100) times that at E/100. Both sides evaluate the same closed form in double:
  // 1e-12 relative is round-off; a wrong constant moves it by per mille.
  for (double e : {3.24e11, 3.24e9}) {
    const double g = e / (2 * (1 + 0.28));
    const double t_r = M_PI * 1e-3 / ((0.1631 * 0.28 + 0.8766) * std::sqrt(g / 19350));
    EXPECT_NEAR(rayleigh_time_s(1e-3, e, 0.28, 19350) / t_r, 1.0, 1e-12) << e;
  }
  EXPECT_NEAR(rayleigh_time_s(1e-3, 3.24e11, 0.28, 19350), 1.332e-6, 0.001e-6);
}

}  // namespace
}  // namespace pdrig::test::dem
