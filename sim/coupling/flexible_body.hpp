#pragma once
// The damper gear's finite-element body reduced to its clamped elastic modes, built once
// and shared (const) by every run of a sweep (docs/model.md sections 5-7).
//
// Model: the gear body of sim/fem (gear_body Gmsh mesh, Tet4/Tet10, linear elasticity,
// consistent mass) CLAMPED at the bore node set. Its modes are elastic modes relative to
// the hub; the hub's rigid motion (x1, y1, th1) is the lumped gear model's. Kept: the
// lowest N modes, mass-normalised, modal damping ratio zeta. All positions and vectors are
// in the gear-fixed (co-rotating) frame of the mesh: gear axis z through the origin, body
// 0 <= z <= face width, cavity 0 on +x.
//
// Hub participation factors L_rd = phi_r^T (M r_d) for the rigid influence vectors r_d of
// translation x, y and rotation about z (the gear axis through the origin). M r_d is the
// product with the UNREDUCED consistent mass, so it includes the coupling M_fc r_c between
// the free nodes and the clamped bore nodes: with it the force the body puts on the hub is
// exactly  F_hub = sum(applied nodal forces) - sum_r L_r q_r''  (premultiply the unreduced
// equations of motion by r_d^T; r_d^T K = 0). ModalResult::participation uses the free-DOF
// mass only (phi^T M_ff r_f) and misses that term; tests/verification/flexible_body checks
// the difference against a direct sparse solve.
//
// Units: SI (m, kg, N, s). Shapes [1/sqrt(kg)], participation [sqrt(kg)], [sqrt(kg) m].
#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "config/params.hpp"
#include "sim/fem/gear_body.hpp"
#include "sim/fem/mesh.hpp"
#include "sim/fem/mode_superposition.hpp"
#include "sim/fem/tet_element.hpp"
#include "sim/fem/wall_surface.hpp"

namespace pdrig::sim::coupling {

/// What the `flexible_body` JSON object describes (docs/flexible-body.md).
struct FlexibleBodySpec {
  fem::GearBodySpec gear;             ///< geometry and mesh (sim/fem/gear_body.hpp)
  fem::Material material;             ///< of the gear body
  int modes = 0;                      ///< elastic modes kept, >= 1
  double damping_ratio = 0;           ///< zeta of every kept mode, >= 0
  Eigen::Vector3d sensor_point_m = Eigen::Vector3d::Zero();  ///< gear-fixed; nearest node is the sensor
  std::string clamp_set = "bore";     ///< node set held by the hub
  std::string cavity_set = "cavity_0";  ///< the damper cavity's wall
  std::string rim_set = "rim";        ///< where the mesh force acts
  int axial_stations = 0;             ///< slice replication K; 0: round(load scale)
  bool two_way = true;                ///< "coupling": "two_way" (default) | "one_way" (FlexibleGearOptions)
  bool elastic_walls = true;          ///< "elastic_walls": "rigid_part" (default) | "full" | "none" (FlexibleGearOptions)
  bool full_walls = false;            ///< "elastic_walls": "full": the DEM walls deform with the body
  /// "static_correction": "mesh_contact" | "none": the residual flexibility at the mesh
  /// contact (FlexibleBodyModel::rim_residual_compliance_m_per_n), sampled at this many
  /// gear-fixed angles (static_correction_angles, C++ only).
  bool static_correction = false;
  int static_correction_angles = 360;
  /// "mode_shift": {"mode": k, "factor": f}: kept mode k (1-based, in the ascending order of
  /// the modal solve) at f times its frequency, f in [0.5, 2], its shape and participation
  /// unchanged (its modal stiffness times f^2): a control that moves one mode alone, so that
  /// a response that follows it shows a resonance effect. 0: none.
  int shifted_mode = 0;
  double mode_frequency_factor = 1.0;
  /// "hub_attachment": {"mass_kg", "inertia_kg_m2", "description"}: parts that move rigidly
  /// with the hub and are not in the FE mesh (a shaft's share, a flange), stated so that the
  /// lumped driver (gear_pair.driver, the hub's rigid mass M_rr) can be checked against the
  /// body plus them. It does not enter the equations: M_rr stays the lumped driver's. 0: none.
  double hub_attachment_mass_kg = 0;
  double hub_attachment_inertia_kg_m2 = 0;
  std::string hub_attachment_description;
};

/// Reads the `flexible_body` object: "gear" (file name, resolved against base_dir, or an
/// object in the format of config/fem/paper-gear.json), "material" {youngs_modulus_pa,
/// poisson_ratio, density_kg_per_m3}, "modes", "damping_ratio", "sensor_point_m" [x, y, z];
/// optional "clamp_set", "cavity_set", "rim_set", "axial_stations", "coupling" ("two_way" |
/// "one_way", default "two_way"; the former "feedback" key is rejected with a pointer to it),
/// "elastic_walls" ("rigid_part" | "full" | "none", default "rigid_part"), "static_correction"
/// ("mesh_contact" | "none", default "none"), "mode_shift" ({"mode": k, "factor": f}),
/// "hub_attachment" ({"mass_kg" >= 0, "inertia_kg_m2" >= 0, "description"}).
/// Unknown keys are rejected; errors name the file and key.
FlexibleBodySpec flexible_body_spec_from_params(const config::Params& p, const std::filesystem::path& base_dir);

/// Axial band of rim nodes sorted by their angle about the gear axis (for the mesh force).
struct RimBand {
  std::vector<int> load_index;  ///< index into FlexibleBodyModel::load_nodes
  std::vector<double> angle_rad;  ///< ascending, in [-pi, pi)
};

struct FlexibleBodyModel {
  FlexibleBodySpec spec;
  fem::Mesh mesh;
  fem::DofMap dofs;                    ///< clamp_set fixed
  Eigen::VectorXd omega_rad_per_s;     ///< kept modes, ascending
  Eigen::VectorXd zeta;
  fem::ModalBasis basis;               ///< shapes_full: 3 * nodes x modes
  Eigen::MatrixXd hub_participation;   ///< modes x 3: x, y, rotation z (with M_fc, see top)
  Eigen::MatrixXd free_participation;  ///< modes x 3 from ModalResult (free-DOF mass only)
  double body_mass_kg = 0;             ///< rho * volume (mesh)
  double body_inertia_kg_m2 = 0;       ///< about the gear axis, r_z^T M_ff r_z (free DOFs)

  fem::WallSurface cavity;             ///< faces of cavity_set (the DEM-facing wall)
  double cavity_z_lo_m = 0, cavity_z_hi_m = 0;
  double rim_radius_m = 0;

  /// Nodes that can carry load (cavity faces, rim) and their shape rows: 3 * load_nodes x modes.
  std::vector<int> load_nodes;
  std::vector<int> load_index_of_node;  ///< node -> index into load_nodes, -1 if none
  Eigen::MatrixXd load_shapes;
  std::vector<RimBand> rim_bands;       ///< equal-height bands over the face width

  int sensor_node = -1;
  Eigen::Matrix<double, 3, Eigen::Dynamic> sensor_shapes;  ///< 3 x modes
  std::vector<int> cavity_nodes;
  Eigen::MatrixXd cavity_shapes;        ///< 3 * cavity nodes x modes

  /// Rigid part of the cavity wall's elastic motion (what the DEM walls follow, see
  /// flexible_gear.hpp): the area-weighted least-squares translation t and small rotation
  /// theta about cavity_centroid_m of the cavity nodes' displacement, u ~ t + theta x (x - c).
  std::vector<double> cavity_node_weight_m2;  ///< per cavity node: its share of the face areas
  Eigen::Vector3d cavity_centroid_m = Eigen::Vector3d::Zero();  ///< area centroid c
  Eigen::Matrix<double, 6, 6> cavity_fit_inverse = Eigen::Matrix<double, 6, 6>::Zero();
  /// Rows t_x, t_y, t_z [m], theta_x, theta_y, theta_z [rad] per unit modal coordinate.
  Eigen::Matrix<double, 6, Eigen::Dynamic> cavity_rigid_shapes;
  /// 3 * cavity nodes x modes: the displacement left when t and theta_z are taken away
  /// (the tilt theta_x, theta_y and the deformation, which the DEM walls do not follow).
  Eigen::MatrixXd cavity_unfollowed_shapes;
  /// [I, -[x - c]x]: displacement at x of the rigid motion (t, theta).
  Eigen::Matrix<double, 3, 6> cavity_rigid_influence(const Eigen::Vector3d& x) const;
  /// (t, theta) of a cavity displacement field u (3 per cavity node, cavity_nodes order).
  Eigen::Matrix<double, 6, 1> fit_cavity_rigid_motion(const Eigen::VectorXd& u) const;

  /// Static correction at the mesh contact (spec.static_correction; empty without it). The
  /// clamped body's in-plane compliance [m/N] (gear-fixed x, y) to a unit rim load spread as
  /// add_rim_force spreads it, at angle phi_j = 2 pi j / M, less the kept modes' part:
  ///   C_res(phi) = W(phi)^T K^-1 W(phi) - (Phi^T W)^T Omega^-2 (Phi^T W),  W = [w_x, w_y]
  /// (the residual flexibility of the truncated modal basis; K^-1 by a direct sparse solve).
  /// It is >= 0 (Rayleigh: every omitted mode adds g_r^2 / omega_r^2).
  std::vector<Eigen::Matrix2d> rim_residual_compliance_m_per_n;
  /// C_res at any angle: periodic linear interpolation of the samples; zero without them.
  Eigen::Matrix2d rim_residual_compliance(double angle_rad) const;

  double mesh_seconds = 0, assembly_seconds = 0, modal_seconds = 0, static_correction_seconds = 0;

  /// Index of the cavity triangle nearest to `point_m` (the one containing its projection
  /// when there is one); `closest_m` gets the nearest point on it (corner triangle).
  int locate_cavity_triangle(const Eigen::Vector3d& point_m, Eigen::Vector3d& closest_m) const;

  /// Adds a force [N, gear-fixed] acting on the rim at gear-fixed angle `angle_rad`,
  /// spread uniformly over the face width (equal share per band) and, in each band, over
  /// the two nodes bracketing the angle by linear interpolation in angle. Accumulates into
  /// a load vector over load_nodes (3 per node).
  void add_rim_force(double angle_rad, const Eigen::Vector3d& force_n, Eigen::VectorXd& load) const;
  /// The same as (load node index, weight) pairs; the weights sum to 1.
  void rim_weights(double angle_rad, std::vector<std::pair<int, double>>& out) const;

  // Triangle lookup grid over the cavity (built with the model).
  Eigen::Vector3d grid_lo_m = Eigen::Vector3d::Zero();
  double grid_cell_m = 0;
  std::array<int, 3> grid_n{0, 0, 0};
  std::vector<int> grid_offset, grid_triangles;
};

/// Closest point of triangle abc to p.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          const Eigen::Vector3d& c);

using FlexibleBodyProgress = std::function<void(const std::string& stage)>;

/// Meshes the body (Gmsh), assembles, solves the clamped modes and prepares the load
/// mapping. Takes seconds for the paper gear: build once, share across runs.
std::shared_ptr<const FlexibleBodyModel> build_flexible_body_model(const FlexibleBodySpec& spec,
                                                                   const FlexibleBodyProgress& progress = {});
/// The same on a given mesh (must carry the spec's clamp, cavity and rim node sets).
std::shared_ptr<const FlexibleBodyModel> build_flexible_body_model(fem::Mesh mesh, const FlexibleBodySpec& spec,
                                                                   const FlexibleBodyProgress& progress = {});

}  // namespace pdrig::sim::coupling
