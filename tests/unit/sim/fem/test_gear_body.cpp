// Parametric gear body (Gmsh OCC): volume against the analytic body volume, named sets, a
// modal run, input errors. Meshing error bound on the volume: every circular edge of radius R
// (bore, holes, rim; walls straight along z over the face width F) is approximated by chords
// of length <= s (the mesh size). Tet4, straight chords: area lost per circle <= 2 pi R / s
// segments * s^3 / (12 R) = pi s^2 / 6. Tet10, parabolic arcs through the arc's midpoint:
// <= s^4 / (150 R^2) (0.0064 s^4 / R^2 evaluated for s / R <= 0.9). The volume error is
// bounded by F times the sum over the circles.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <omp.h>

#include "sim/fem/assembly.hpp"
#include "sim/fem/gear_body.hpp"
#include "sim/fem/mesh_io.hpp"
#include "sim/fem/modal.hpp"
#include "sim/fem/plate_mesh.hpp"
#include "tests/support/temp_dir.hpp"

namespace pdrig::sim::fem {
namespace {

GearBodySpec paper_gear(double size_m, ElementType type) {
  GearBodySpec s = load_gear_body(std::filesystem::path(PDRIG_SOURCE_DIR) / "config" / "fem" / "paper-gear.json");
  s.mesh_size_m = size_m;
  s.element = type;
  return s;
}

double volume_error_bound(const GearBodySpec& s) {
  std::vector<double> radii{s.pitch_radius_m(), s.bore_diameter_m / 2};
  for (int i = 0; i < s.hole_count; ++i) radii.push_back(s.hole_diameter_m / 2);
  if (!s.solid_web()) {  // recess edges: circles of the web faces, of height web/face steps
    radii.push_back(s.rim_inner_radius_m());
    radii.push_back(s.hub_outer_radius_m());
  }
  const double h = s.mesh_size_m;
  double area = 0;
  for (double r : radii) area += s.element == ElementType::tet4 ? M_PI * h * h / 6 : std::pow(h, 4) / (150 * r * r);
  return area * s.face_width_m;
}

TEST(GearBody, paper_gear_config_describes_the_rig_gear) {
  const auto s = paper_gear(0.012, ElementType::tet10);
  EXPECT_DOUBLE_EQ(s.pitch_radius_m(), 0.15);
  EXPECT_EQ(s.hole_count, 4);
  EXPECT_DOUBLE_EQ(s.hole_diameter_m, 0.07);
  EXPECT_DOUBLE_EQ(s.face_width_m, 0.13);
  // Solid blank: pi (r_p^2 - r_b^2) F - 4 pi r_h^2 F.
  EXPECT_NEAR(s.volume_m3(), M_PI * 0.13 * (0.15 * 0.15 - 0.03 * 0.03 - 4 * 0.035 * 0.035), 1e-15);
}

TEST(GearBody, mesh_volume_matches_the_analytic_body_within_the_chord_error) {
  for (auto type : {ElementType::tet4, ElementType::tet10}) {
    const auto s = paper_gear(0.025, type);
    const Mesh m = make_gear_body_mesh(s);
    EXPECT_EQ(m.type, type);
    const double err = std::abs(volume_m3(m) - s.volume_m3()), bound = volume_error_bound(s);
    std::printf("%s: %zu elements, volume %.6e m^3, analytic %.6e, error %.2e (bound %.2e)\n",
                element_type_name(type), m.element_count(), volume_m3(m), s.volume_m3(), err, bound);
    EXPECT_LT(err, bound);
  }
}

TEST(GearBody, webbed_gear_volume_matches_and_has_the_named_sets) {
  GearBodySpec s = paper_gear(0.015, ElementType::tet10);
  s.web_thickness_m = 0.05;
  s.rim_thickness_m = 0.0175;  // rim inner 0.12 m
  s.hub_thickness_m = 0.02;    // hub outer 0.05 m
  s.hole_diameter_m = 0.05;    // holes 0.065 .. 0.115 m
  s.hole_pitch_radius_m = 0.09;
  const Mesh m = make_gear_body_mesh(s);
  EXPECT_LT(std::abs(volume_m3(m) - s.volume_m3()), volume_error_bound(s));
  for (const char* name : {"bore", "rim", "cavity_0", "cavity_1", "cavity_2", "cavity_3"})
    EXPECT_FALSE(m.node_set(name).empty()) << name;
}

TEST(GearBody, cavity_sets_lie_on_their_holes_and_msh_round_trips) {
  test::TempDir dir;
  const auto s = paper_gear(0.025, ElementType::tet10);
  const Mesh m = make_gear_body_mesh(s, dir / "gear.msh");
  ASSERT_EQ(m.element_sets.count("gear"), 1u);
  EXPECT_EQ(m.element_set("gear").size(), m.element_count());
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d c = s.hole_pitch_radius_m * Eigen::Vector2d(std::cos(i * M_PI / 2), std::sin(i * M_PI / 2));
    const auto& set = m.node_set("cavity_" + std::to_string(i));
    ASSERT_GT(set.size(), 20u);
    for (int n : set) EXPECT_NEAR((m.nodes_m[n].head<2>() - c).norm(), 0.035, 1e-9) << "cavity_" << i;
  }
  for (int n : m.node_set("bore")) EXPECT_NEAR(m.nodes_m[n].head<2>().norm(), 0.03, 1e-9);
  for (int n : m.node_set("rim")) EXPECT_NEAR(m.nodes_m[n].head<2>().norm(), 0.15, 1e-9);
  // The written .msh reads back to the same mesh and sets.
  const Mesh r = read_mesh(dir / "gear.msh");
  EXPECT_EQ(r.node_count(), m.node_count());
  EXPECT_EQ(r.element_count(), m.element_count());
  EXPECT_EQ(r.node_set("cavity_2").size(), m.node_set("cavity_2").size());
  EXPECT_NEAR(volume_m3(r), volume_m3(m), 1e-12);
}

TEST(GearBody, modal_analysis_of_the_clamped_body_runs) {
  const auto s = paper_gear(0.03, ElementType::tet10);
  const Mesh m = make_gear_body_mesh(s);
  const auto sys = assemble(m, {2.06e11, 0.3, 7850}, DofMap::fix_nodes(m.node_count(), m.node_set("bore")));
  ModalOptions opt;
  opt.modes = 6;
  const auto r = solve_modes(sys, m, opt);
  for (int i = 0; i < 6; ++i) {
    EXPECT_GT(r.frequencies_hz[i], 100.0);
    if (i > 0) {
      EXPECT_GE(r.frequencies_hz[i], r.frequencies_hz[i - 1]);
    }
  }
  // Free-DOF translational mass r^T M r is the body's mass less the clamped bore nodes' share.
  EXPECT_LT(r.total_mass[0], 7850 * volume_m3(m));
  EXPECT_GT(r.total_mass[0], 0.9 * 7850 * volume_m3(m));
  std::printf("paper gear h=0.03: %zu free DOF, f1..f6 = %.0f %.0f %.0f %.0f %.0f %.0f Hz\n", sys.dofs.free_count(),
              r.frequencies_hz[0], r.frequencies_hz[1], r.frequencies_hz[2], r.frequencies_hz[3], r.frequencies_hz[4],
              r.frequencies_hz[5]);
}

TEST(GearBody, rejects_holes_that_cut_the_teeth_and_names_the_key) {
  GearBodySpec s = paper_gear(0.02, ElementType::tet10);
  s.hole_pitch_radius_m = 0.11;  // 0.11 + 0.035 > root radius 0.1375
  try {
    s.check();
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("holes"), std::string::npos) << e.what();
  }
  test::TempDir dir;
  std::ofstream(dir / "bad.json") << R"({"gear": {"module_m": 0.01, "teeth": 30, "face_width_m": 0.13,
    "rim_thickness_m": 0, "web_thickness_m": 0.13, "hub_thickness_m": 0, "bore_diameter_m": -0.06,
    "teeth_model": "equivalent_rim"}, "mesh": {"size_m": 0.01, "element": "tet10"}})";
  try {
    load_gear_body(dir / "bad.json");
    FAIL() << "no error";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bore_diameter_m"), std::string::npos) << e.what();
  }
}

TEST(AnnularPlateMesh, has_layers_sets_and_the_annulus_volume) {
  // Tet10 chord bound as above, per circle s^4 / (150 R^2), times the thickness.
  const AnnularPlateSpec p{0.02, 0.1, 0.002, 0.02, 0.005, 3, ElementType::tet10};
  const Mesh m = make_annular_plate_mesh(p);
  const double exact = M_PI * (0.1 * 0.1 - 0.02 * 0.02) * 0.002;
  const double bound = 0.002 * (std::pow(0.02, 4) / (150 * 0.01) + std::pow(0.005, 4) / (150 * 0.0004));
  EXPECT_LT(std::abs(volume_m3(m) - exact), bound);
  for (int n : m.node_set("inner")) EXPECT_NEAR(m.nodes_m[n].head<2>().norm(), 0.02, 1e-12);
  for (int n : m.node_set("outer")) EXPECT_NEAR(m.nodes_m[n].head<2>().norm(), 0.1, 1e-12);
  for (int n : m.node_set("top")) EXPECT_NEAR(m.nodes_m[n].z(), 0.002, 1e-15);
  // Structured through the thickness: 2 * layers + 1 node levels (Tet10), all z on them; the
  // arc centre points of the geometry are not mesh nodes (every node is used by an element).
  std::set<long> levels;
  for (const auto& x : m.nodes_m) levels.insert(std::lround(x.z() / (0.002 / 6)));
  EXPECT_EQ(levels.size(), 7u);
  std::vector<char> used(m.node_count(), 0);
  for (int c : m.connectivity) used[c] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
  EXPECT_THROW(make_annular_plate_mesh({0.1, 0.02, 0.002, 0.02, 0, 2, ElementType::tet4}), std::invalid_argument);
}

// Gmsh sets OpenMP's thread count to its own (1) when it starts; meshing must leave the
// caller's count alone (the DEM's force loop of a coupled run uses it afterwards).
TEST(AnnularPlateMesh, meshing_keeps_the_callers_openmp_thread_count) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(3);
  (void)make_annular_plate_mesh({0.02, 0.1, 0.002, 0.02, 0.01, 1, ElementType::tet4});
  EXPECT_EQ(omp_get_max_threads(), 3);
  omp_set_num_threads(saved);
}

}  // namespace
}  // namespace pdrig::sim::fem
