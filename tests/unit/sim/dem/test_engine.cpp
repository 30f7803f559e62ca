// Engine mechanics: results independent of the thread count (bitwise: every sum runs in a
// fixed order), contact history surviving list rebuilds and re-sorting, periodic axis,
// fill determinism, resultant wall load = sum of element loads.
#include <gtest/gtest.h>
#include <omp.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "sim/dem/scenario.hpp"
#include "tests/verification/dem/dem_setup.hpp"

namespace pdrig::test::dem {
namespace {

constexpr double kR = 1e-3;

// An empty 32 x 30 mm capped-cylinder cavity, 2 mm tungsten spheres' time step, moving as `fm`.
std::unique_ptr<Engine> cavity(const Vec3& gravity, int resort_interval, const FrameMotion& fm) {
  MaterialTable mats = rig_materials(0.5, 0.3, 0.01, 0.01);
  EngineOptions opt;
  opt.skin_m = 0.2 * kR;
  opt.gravity_m_per_s2 = gravity;
  opt.resort_interval = resort_interval;
  opt.dt_s = 0.2 * rayleigh_time_s(kR, mats.scaled_youngs_modulus_pa(0), 0.28, 19350.0);
  auto eng = std::make_unique<Engine>(std::move(mats), law("hertz_mindlin"), opt);
  eng->set_walls(make_capped_cylinder(0.016, 0.03, Vec3(0, 0, 0), 32, 8), 1);
  eng->set_frame(fm);
  return eng;
}

std::unique_ptr<Engine> bed(int resort_interval, int n_side = 11) {
  FrameMotion fm;
  fm.kind = FrameKind::co_rotating;
  fm.speed_rad_per_s = 30;
  fm.axis_origin_m = Vec3(-0.1, 0, 0);
  fm.vibration_amplitude_m = 1e-5;
  fm.vibration_frequency_hz = 200;
  auto eng = cavity(Vec3(0, -9.81, 0), resort_interval, fm);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.05e-3, 0.05e-3);
  for (const Vec3& p : fill_cylinder(0.016, 0.03, Vec3(0, 0, 0), kR, n_side * n_side * 10, 5))
    eng->add_particle({p + Vec3(jitter(rng), jitter(rng), jitter(rng)), Vec3(jitter(rng), jitter(rng), 0) * 1e4,
                       Vec3::Zero(), kR, 0});
  return eng;
}

std::vector<Vec3> positions_by_id(const Engine& e) {
  std::vector<Vec3> p(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) p[e.id(i)] = e.position(i);
  return p;
}

TEST(DemEngine, results_are_bitwise_independent_of_the_thread_count) {
  const int saved = omp_get_max_threads();
  std::vector<std::vector<Vec3>> runs;
  std::vector<double> dissipated;
  for (int t : {1, 2, 3}) {
    omp_set_num_threads(t);
    auto e = bed(5);
    ASSERT_GE(e->size(), 1024u);  // large enough for the parallel path
    e->step(400);
    runs.push_back(positions_by_id(*e));
    dissipated.push_back(e->energies().dissipated_total_j());
    EXPECT_GT(e->stats().pair_contacts, 20);
  }
  omp_set_num_threads(saved);
  for (std::size_t k = 1; k < runs.size(); ++k) {
    EXPECT_EQ(dissipated[k], dissipated[0]);
    for (std::size_t i = 0; i < runs[0].size(); ++i) ASSERT_EQ(runs[k][i], runs[0][i]) << "particle " << i;
  }
}

// The force sums (integrator.cpp: each particle's own pairs' sum plus the sum of its
// partners' forces, owners decreasing, partners of a later thread's range through shares)
// are the exact sum of the particle's pair forces up to the round-off of a sum of m terms,
// |error| <= (m - 1) u sum |F| with u = 2^-53 (Higham, Accuracy and Stability of Numerical
// Algorithms, 2002, eq. 4.4; one more addition joins the two partial sums), at 1, 2 and 3
// threads, with the same bits: a partner sum or share lost or added twice at a thread
// boundary would be off by a whole contact force. Any summation order obeys the bound, so
// it also bounds what the change of the order (session 12, bench/dem/README.md) changed:
// at most twice the bound per force evaluation.
TEST(DemEngine, each_force_is_the_sum_of_its_pair_forces_to_round_off_at_every_thread_count) {
  const int saved = omp_get_max_threads();
  std::vector<std::vector<Vec3>> forces;
  for (int t : {1, 2, 3}) {
    omp_set_num_threads(t);
    EngineOptions opt;
    opt.skin_m = 0.2 * kR;
    opt.dt_s = 1e-8;
    MaterialTable mats = rig_materials(0.5, 0.3, 0.01);
    Engine e(std::move(mats), law("hertz_mindlin"), opt);
    // A compressed cubic lattice (spacing 1.98 mm: 20 um overlaps) with jitter and random
    // velocities and spins, so that normal, damping and tangential parts all contribute.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    constexpr int kSide = 11;  // 1331 particles: the parallel path
    for (int a = 0; a < kSide; ++a)
      for (int b = 0; b < kSide; ++b)
        for (int c = 0; c < kSide; ++c)
          e.add_particle({Vec3(a, b, c) * 1.98e-3 + 5e-6 * Vec3(u(rng), u(rng), u(rng)),
                          0.01 * Vec3(u(rng), u(rng), u(rng)), 10.0 * Vec3(u(rng), u(rng), u(rng)), kR, 0});
    e.keep_pair_forces(true);
    e.prepare();
    std::vector<std::array<long double, 3>> exact(e.size(), {0, 0, 0});
    std::vector<Vec3> magnitude(e.size(), Vec3::Zero());
    std::vector<int> terms(e.size(), 0);
    for (const PairContact& pc : e.pair_contacts()) {
      for (int k = 0; k < 3; ++k) {
        exact[pc.id_i][k] += pc.force_on_i_n[k];
        exact[pc.id_j][k] -= pc.force_on_i_n[k];
      }
      magnitude[pc.id_i] += pc.force_on_i_n.cwiseAbs();
      magnitude[pc.id_j] += pc.force_on_i_n.cwiseAbs();
      ++terms[pc.id_i];
      ++terms[pc.id_j];
    }
    std::vector<Vec3> by_id(e.size());
    int with_six = 0;
    for (std::size_t i = 0; i < e.size(); ++i) {
      const int id = e.id(i);
      by_id[id] = e.force(i);
      with_six += terms[id] >= 6;
      for (int k = 0; k < 3; ++k) {
        const double bound = terms[id] * std::ldexp(1.0, -53) * magnitude[id][k];
        ASSERT_LE(std::abs(static_cast<long double>(e.force(i)[k]) - exact[id][k]), bound)
            << "particle id " << id << " axis " << k << " at " << t << " thread(s), " << terms[id] << " contacts";
      }
    }
    EXPECT_GT(with_six, 700);  // the lattice's interior: six contacts each
    forces.push_back(by_id);
  }
  omp_set_num_threads(saved);
  for (std::size_t k = 1; k < forces.size(); ++k)
    for (std::size_t i = 0; i < forces[0].size(); ++i) ASSERT_EQ(forces[k][i], forces[0][i]) << "particle " << i;
}

TEST(DemEngine, re_sorting_changes_storage_order_but_not_the_physics) {
  auto a = bed(0), b = bed(1);  // never / at every list build
  a->step(200);
  b->step(200);
  EXPECT_GT(b->stats().resorts, 1);
  EXPECT_GT(b->stats().list_builds, 1);
  bool moved = false;
  for (std::size_t i = 0; i < b->size(); ++i) moved |= b->id(i) != static_cast<int>(i);
  EXPECT_TRUE(moved);
  // Same forces in a different summation order: equal to round-off growth over 200 steps.
  const auto pa = positions_by_id(*a), pb = positions_by_id(*b);
  double worst = 0;
  for (std::size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, (pa[i] - pb[i]).norm());
  EXPECT_LT(worst, 1e-9);
}

// The lists follow the cavity: an inertial-frame cavity orbiting the gear axis carries the
// bed many skins between builds, and a rigid motion changes no distance, so builds are due
// only when particles move relative to the cavity. (1) A loose lattice launched with the
// orbit's velocity (no gravity, no vibration, no contact) needs no build while it travels
// 10 skins (free particles leave the circle by w^2 r t^2 / 2 = 0.1 of the skin by then;
// a test on inertial displacements would build 20 times). (2) A bed shaken by gravity and vibration in the orbiting cavity: at every
// check, the contacts the lists found equal a brute-force count over all pairs (a build
// that came too late would miss contacts).
TEST(DemEngine, lists_follow_the_orbiting_cavity_and_miss_no_contact) {
  auto engine = [](bool shaken) {
    FrameMotion fm;
    fm.kind = FrameKind::inertial;
    fm.speed_rad_per_s = 100;
    fm.axis_origin_m = Vec3(-0.1, 0, 0);
    fm.vibration_amplitude_m = shaken ? 2e-5 : 0.0;
    fm.vibration_frequency_hz = 300;
    auto e = cavity(shaken ? Vec3(0, -9.81, 0) : Vec3::Zero(), EngineOptions{}.resort_interval, fm);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> jitter(-0.05e-3, 0.05e-3);
    const double spacing = shaken ? 0.0 : 0.5e-3;  // a gap between lattice neighbours
    for (const Vec3& p : fill_cylinder(0.016 - spacing, 0.03 - spacing, Vec3(0, 0, 0), kR + spacing, shaken ? 1200 : 800, 5)) {
      const Vec3 x = shaken ? p + Vec3(jitter(rng), jitter(rng), jitter(rng)) : p;
      const Vec3 v_orbit = Vec3(0, 0, fm.speed_rad_per_s).cross(x - fm.axis_origin_m);
      const Vec3 v_random = shaken ? Vec3(Vec3(jitter(rng), jitter(rng), 0) * 1e3) : Vec3(Vec3::Zero());
      e->add_particle({x, v_orbit + v_random, Vec3::Zero(), kR, 0});
    }
    return e;
  };
  {
    auto e = engine(false);
    const Vec3 x0 = e->position(e->index_of(0));
    e->step(1);
    const long long builds = e->stats().list_builds;
    const long long steps = static_cast<long long>(10 * 0.2 * kR / (100 * 0.1 * e->dt_s()));
    e->step(steps);
    EXPECT_GT((e->position(e->index_of(0)) - x0).norm(), 9 * 0.2 * kR);
    EXPECT_EQ(e->stats().list_builds, builds) << "over " << steps << " steps";
    EXPECT_EQ(e->stats().pair_contacts, 0);
  }
  auto e = engine(true);
  long long checked = 0;
  for (int k = 0; k < 40; ++k) {
    e->step(25);
    long long brute = 0;
    for (std::size_t i = 0; i < e->size(); ++i)
      for (std::size_t j = i + 1; j < e->size(); ++j)
        brute += (e->position(i) - e->position(j)).squaredNorm() < 4 * kR * kR;
    EXPECT_EQ(e->stats().pair_contacts, brute) << "after " << 25 * (k + 1) << " steps";
    checked += brute;
  }
  EXPECT_GT(checked, 40 * 30);         // a bed in contact, not a gas
  EXPECT_GT(e->stats().list_builds, 3);  // and one that moves in its cavity
}

// A sphere sliding-then-sticking on another held by friction: the tangential spring must
// keep its value across forced list rebuilds. The reference is the same contact with a
// skin so large that the list is never rebuilt: a spring kept across rebuilds makes the
// two runs the same contact history, so the final slip rates agree to round-off (both
// runs evaluate the same pair with the same operands: 1e-15 m/s, 1e-12 of the slip, is
// round-off only); a spring lost or
// partly lost at a rebuild changes the slip rate by the order of the slip itself
// (~1e-3 m/s here), which the old bound (below half the initial 0.01 m/s) let pass: with
// 10 % of the spring lost at each rebuild the slip rate is 9.2e-7 m/s against -1.3e-3.
TEST(DemEngine, tangential_history_survives_list_rebuilds) {
  auto run = [](double skin_m, int resort_interval, long long& builds) {
    MaterialTable mats = rig_materials(0.5, 0.5, 0.0);
    EngineOptions opt;
    opt.skin_m = skin_m;
    opt.resort_interval = resort_interval;
    opt.dt_s = 2e-8;
    Engine e(std::move(mats), law("hertz_mindlin"), opt);
    e.add_particle({Vec3(0, 0, 0), Vec3::Zero(), Vec3::Zero(), kR, 0});
    e.add_particle({Vec3(0, 0, 2 * kR - 1e-7), Vec3(0.01, 0, 0), Vec3::Zero(), kR, 0});
    const long long builds0 = e.stats().list_builds;
    e.step(2000);
    builds = e.stats().list_builds - builds0;
    const std::size_t top = e.index_of(1), bottom = e.index_of(0);
    return (e.velocity(top) - e.velocity(bottom)).x() - kR * (e.omega(top).y() + e.omega(bottom).y());
  };
  long long rebuilds = 0, once = 0;
  const double vt = run(1e-9, 1, rebuilds);         // tiny skin: rebuilt almost every step
  const double vt_ref = run(0.5 * kR, 1000000, once);  // never rebuilt after the first
  EXPECT_GT(rebuilds, 100);
  EXPECT_LE(once, 1);  // the first build, at the first step
  std::printf("slip rate %.17g m/s with %lld rebuilds, %.17g m/s without\n", vt, rebuilds, vt_ref);
  EXPECT_NEAR(vt, vt_ref, 1e-15);  // measured: bit for bit equal (-1.3241515668684584e-3 m/s)
  // And the spring acts: without it the top sphere would keep sliding at ~0.01 m/s.
  EXPECT_LT(std::abs(vt_ref), 0.005);
}

TEST(DemEngine, periodic_axis_lets_particles_cross_and_interact_across_the_boundary) {
  MaterialTable mats = rig_materials(1.0, 0.0, 0.0);
  EngineOptions opt;
  opt.skin_m = 0.2 * kR;
  opt.periodic_z = true;
  opt.z_lo_m = 0;
  opt.z_hi_m = 0.01;
  opt.dt_s = 1e-8;
  Engine e(std::move(mats), law("hertz_mindlin"), opt);
  // Two spheres approaching through the periodic boundary z = 0 / 0.01.
  e.add_particle({Vec3(0, 0, 0.0095), Vec3(0, 0, 1.0), Vec3::Zero(), kR, 0});
  e.add_particle({Vec3(0, 0, 0.0019), Vec3(0, 0, -1.0), Vec3::Zero(), kR, 0});
  e.step(200000);
  // Elastic head-on collision of equal spheres: velocities exchanged.
  EXPECT_NEAR(e.velocity(e.index_of(0)).z(), -1.0, 1e-3);
  EXPECT_NEAR(e.velocity(e.index_of(1)).z(), 1.0, 1e-3);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_GE(e.position(i).z(), 0.0);
    EXPECT_LT(e.position(i).z(), 0.01);
  }
}

TEST(DemEngine, fill_is_deterministic_per_seed_and_overlap_free) {
  const auto a = fill_cylinder(0.01, 0.02, Vec3(0, 0, 0), kR, 500, 11);
  const auto b = fill_cylinder(0.01, 0.02, Vec3(0, 0, 0), kR, 500, 11);
  const auto c = fill_cylinder(0.01, 0.02, Vec3(0, 0, 0), kR, 500, 12);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LE(std::hypot(a[i].x(), a[i].y()), 0.01 - kR);
    for (std::size_t j = i + 1; j < a.size(); ++j) ASSERT_GE((a[i] - a[j]).norm(), 2 * kR);
  }
  EXPECT_THROW(fill_cylinder(0.01, 0.02, Vec3(0, 0, 0), kR, 100000, 1), config::ConfigError);
}

TEST(DemEngine, resultant_wall_load_is_the_sum_of_element_loads) {
  auto e = bed(5, 8);
  e->step(300);
  Vec3 f = Vec3::Zero();
  for (const Vec3& x : e->wall_loads().force_n) f += x;
  const Vec3 total = e->wall_loads().total_force_n;
  EXPECT_GT(total.norm(), 0);
  EXPECT_NEAR((f - total).norm(), 0, 1e-12 * total.norm());
  Vec3 g = Vec3::Zero();
  for (const auto& c : e->wall_contacts()) g += c.force_on_wall_n;
  EXPECT_NEAR((g - total).norm(), 0, 1e-12 * total.norm());
}

// The wall-candidate grid grows each triangle by the largest radius plus the skin. A
// particle larger than any before, added after the grid was built, must still find the wall
// it overlaps: a 5 mm sphere 10 um into the cavity's 16 mm side wall, added after a 1 mm one
// built the grid (reach 1.2 mm), must touch it and be pushed inwards (-x).
TEST(DemEngine, a_larger_particle_added_later_still_finds_the_walls) {
  auto eng = cavity(Vec3::Zero(), 20, FrameMotion{});
  eng->add_particle({Vec3(0, 0, 0.015), Vec3::Zero(), Vec3::Zero(), kR, 0});
  eng->prepare();
  EXPECT_TRUE(eng->wall_contacts().empty());
  const double big = 5 * kR;
  const int id = eng->add_particle({Vec3(0.016 - big + 1e-5, 0, 0.015), Vec3::Zero(), Vec3::Zero(), big, 0});
  eng->step(1);
  bool touches = false;
  for (const WallContact& c : eng->wall_contacts()) touches |= c.id == id;
  EXPECT_TRUE(touches);
  EXPECT_LT(eng->velocity(eng->index_of(id)).x(), 0.0);
}

TEST(DemEngine, energies_need_the_forces_of_the_current_state) {
  FrameMotion fm;
  auto eng = cavity(Vec3(0, -9.81, 0), 20, fm);
  eng->add_particle({Vec3(0, 0, 0.01), Vec3::Zero(), Vec3::Zero(), kR, 0});
  EXPECT_THROW((void)eng->energies(), std::logic_error);  // added since the last evaluation
  eng->prepare();
  const Energies e = eng->energies();  // at rest, off the walls: nothing stored or done
  EXPECT_EQ(e.mechanical_j(), 0.0);
  EXPECT_EQ(eng->energy_balance_residual_j(), 0.0);
  eng->add_particle({Vec3(0, 0, 0.02), Vec3(0, 1, 0), Vec3::Zero(), kR, 0});
  EXPECT_THROW((void)eng->energy_balance_residual_j(), std::logic_error);
  eng->step(1);
  EXPECT_GT(eng->energies().kinetic_translational_j, 0.0);
}

TEST(DemEngine, bad_options_and_particles_are_rejected_with_the_value_and_unit) {
  auto message = [](auto&& make) {
    try {
      make();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EngineOptions opt;
  opt.dt_s = -1e-7;
  EXPECT_EQ(message([&] { Engine(rig_materials(0.5, 0.3, 0.0), law("hertz_mindlin"), opt); }),
            "dem engine: dt_s = -1e-07 s: must be > 0");
  opt.dt_s = 1e-7;
  Engine eng(rig_materials(0.5, 0.3, 0.0), law("hertz_mindlin"), opt);
  EXPECT_EQ(message([&] { eng.add_particle({Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), -0.001, 0}); }),
            "dem particle 0: radius_m = -0.001 m: must be > 0");
  EXPECT_EQ(message([&] { eng.set_walls(make_capped_cylinder(0.01, 0.02, Vec3::Zero(), 8, 2), 7); }),
            "dem walls: material = 7: must be in [0, 2)");
}

}  // namespace
}  // namespace pdrig::test::dem
