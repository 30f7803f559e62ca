#include "sim/coupling/flexible_body.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "sim/fem/assembly.hpp"
#include "sim/fem/modal.hpp"
#include "sim/fem/static_solver.hpp"

namespace pdrig::sim::coupling {

namespace {

using clock_type = std::chrono::steady_clock;
double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

}  // namespace

// Ericson, Real-Time Collision Detection, section 5.1.5 (Voronoi regions of the triangle).
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

namespace {

int index_of_load_node(std::vector<int>& load_nodes, std::vector<int>& index_of, int node) {
  if (index_of[node] < 0) {
    index_of[node] = static_cast<int>(load_nodes.size());
    load_nodes.push_back(node);
  }
  return index_of[node];
}

// The residual compliance samples of FlexibleBodyModel::rim_residual_compliance_m_per_n:
// per angle two unit loads (x, y) spread over the rim like the mesh force, solved in
// batches against one factorisation of the clamped stiffness.
std::vector<Eigen::Matrix2d> rim_residual_compliance_samples(const FlexibleBodyModel& m,
                                                             const fem::SparseMatrix& stiffness, int angles) {
  const fem::StaticSolver solver(stiffness);
  const Eigen::ArrayXd inv_w2 = m.omega_rad_per_s.array().square().inverse();
  std::vector<Eigen::Matrix2d> out(angles);
  std::vector<std::pair<int, double>> w;
  constexpr int batch = 32;  // angles per solve: 64 load columns
  for (int j0 = 0; j0 < angles; j0 += batch) {
    const int nj = std::min(batch, angles - j0);
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m.dofs.free_count()), 2 * nj);
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(m.omega_rad_per_s.size(), 2 * nj);  // Phi^T W
    for (int j = 0; j < nj; ++j) {
      m.rim_weights(2 * M_PI * (j0 + j) / angles, w);
      for (const auto& [i, x] : w)
        for (int a = 0; a < 2; ++a) {
          f(m.dofs.free_of_full[3 * m.load_nodes[i] + a], 2 * j + a) += x;
          g.col(2 * j + a) += x * m.load_shapes.row(3 * i + a).transpose();
        }
    }
    const Eigen::MatrixXd u = solver.solve(f);
    for (int j = 0; j < nj; ++j) {
      const Eigen::Matrix2d fe = f.middleCols(2 * j, 2).transpose() * u.middleCols(2 * j, 2);
      const auto gj = g.middleCols(2 * j, 2);
      const Eigen::Matrix2d modal = gj.transpose() * inv_w2.matrix().asDiagonal() * gj;
      out[j0 + j] = 0.5 * (fe + fe.transpose()) - modal;
    }
  }
  return out;
}

}  // namespace

FlexibleBodySpec flexible_body_spec_from_params(const config::Params& p, const std::filesystem::path& base_dir) {
  FlexibleBodySpec s;
  // "gear": a file name or the object itself.
  std::optional<config::Params> inline_gear;
  try {
    inline_gear = p.child("gear");
  } catch (const config::ConfigError&) {
  }
  if (inline_gear) {
    s.gear = fem::gear_body_from_params(*inline_gear);
  } else {
    const std::filesystem::path file = p.text("gear");
    s.gear = fem::load_gear_body(file.is_absolute() ? file : base_dir / file);
  }
  const auto m = p.child("material");
  s.material.youngs_modulus_pa = m.positive("youngs_modulus_pa");
  s.material.poisson_ratio = m.number_in("poisson_ratio", -1, 0.5, true, true);
  s.material.density_kg_per_m3 = m.positive("density_kg_per_m3");
  m.finish();
  s.modes = static_cast<int>(p.integer_in("modes", 1, 500));
  s.damping_ratio = p.number_in("damping_ratio", 0, 1);
  const auto pt = p.numbers("sensor_point_m");
  if (pt.size() != 3) p.fail("sensor_point_m", "expected [x, y, z] in metres (gear-fixed frame)");
  s.sensor_point_m = {pt[0], pt[1], pt[2]};
  s.clamp_set = p.text_or("clamp_set", "bore");
  s.cavity_set = p.text_or("cavity_set", "cavity_0");
  s.rim_set = p.text_or("rim_set", "rim");
  s.axial_stations = static_cast<int>(p.has("axial_stations") ? p.integer_in("axial_stations", 1, 100000) : 0);
  if (p.has("feedback"))
    p.fail("feedback", "replaced by \"coupling\": \"two_way\" (modes inside the gear model) or \"one_way\" "
                       "(docs/flexible-body.md); staggered feedback was unstable");
  s.two_way = p.choice_or("coupling", {"two_way", "one_way"}, "two_way") == "two_way";
  const std::string walls = p.choice_or("elastic_walls", {"rigid_part", "full", "none"}, "rigid_part");
  s.elastic_walls = walls != "none";
  s.full_walls = walls == "full";
  s.static_correction = p.choice_or("static_correction", {"mesh_contact", "none"}, "none") == "mesh_contact";
  if (p.has("mode_shift")) {
    auto ms = p.child("mode_shift");
    s.shifted_mode = static_cast<int>(ms.integer_in("mode", 1, s.modes));
    s.mode_frequency_factor = ms.number_in("factor", 0.5, 2.0);
    ms.finish();
  }
  if (p.has("hub_attachment")) {
    auto ha = p.child("hub_attachment");
    s.hub_attachment_mass_kg = ha.number_in("mass_kg", 0, 1e6);
    s.hub_attachment_inertia_kg_m2 = ha.number_in("inertia_kg_m2", 0, 1e6);
    s.hub_attachment_description = ha.text("description");
    ha.finish();
  }
  if (s.static_correction && !s.two_way)
    p.fail("static_correction", "\"mesh_contact\" corrects the mesh of the gear model, which only two way sees: "
                                "needs \"coupling\": \"two_way\"");
  p.finish();
  return s;
}

std::shared_ptr<const FlexibleBodyModel> build_flexible_body_model(const FlexibleBodySpec& spec,
                                                                   const FlexibleBodyProgress& progress) {
  if (progress) progress("meshing the gear body (Gmsh)");
  const auto t0 = clock_type::now();
  fem::Mesh mesh = fem::make_gear_body_mesh(spec.gear);
  const double mesh_s = seconds_since(t0);
  auto model = build_flexible_body_model(std::move(mesh), spec, progress);
  const_cast<FlexibleBodyModel&>(*model).mesh_seconds = mesh_s;
  return model;
}

namespace {

// The steps of build_flexible_body_model, in order; each fills its part of the model.

// Hub participation with the unreduced mass: free-free part from ModalResult, plus
// phi^T (M_fc r_c) from the elements that touch clamped nodes.
void set_hub_participation(FlexibleBodyModel& m, const fem::ModalResult& modes) {
  const fem::Mesh& me = m.mesh;
  const int n = m.spec.modes;
  m.free_participation.resize(n, 3);
  m.free_participation.col(0) = modes.participation.col(0);
  m.free_participation.col(1) = modes.participation.col(1);
  m.free_participation.col(2) = modes.participation.col(5);
  const auto rigid = [&](int node, int d) -> Eigen::Vector3d {
    const Eigen::Vector3d& x = me.nodes_m[node];
    if (d == 0) return Eigen::Vector3d::UnitX();
    if (d == 1) return Eigen::Vector3d::UnitY();
    return Eigen::Vector3d(-x.y(), x.x(), 0);  // rotation about z through the origin
  };
  Eigen::MatrixXd mfc_r = Eigen::MatrixXd::Zero(me.node_count() * 3, 3);
  const int npe = fem::nodes_per_element(me.type);
  Eigen::MatrixXd ke, mel;
  std::vector<Eigen::Vector3d> x(npe);
  for (std::size_t e = 0; e < me.element_count(); ++e) {
    const int* en = me.element(e);
    bool touches = false;
    for (int a = 0; a < npe; ++a) touches |= m.dofs.free_of_full[3 * en[a]] < 0;
    if (!touches) continue;
    for (int a = 0; a < npe; ++a) x[a] = me.nodes_m[en[a]];
    fem::element_matrices(me.type, x.data(), m.spec.material, ke, mel, me.element_labels[e]);
    for (int d = 0; d < 3; ++d)
      for (int b = 0; b < npe; ++b) {
        if (m.dofs.free_of_full[3 * en[b]] >= 0) continue;  // only the clamped columns
        const Eigen::Vector3d rb = rigid(en[b], d);
        for (int a = 0; a < npe; ++a) {
          if (m.dofs.free_of_full[3 * en[a]] < 0) continue;  // free rows only
          mfc_r.block<3, 1>(3 * en[a], d) += mel.block<3, 3>(3 * a, 3 * b) * rb;
        }
      }
  }
  m.hub_participation = m.free_participation + m.basis.shapes_full.transpose() * mfc_r;
}

// The cavity wall (the DEM's triangles), its axial extent and its nodes' mode shapes.
void set_cavity_wall(FlexibleBodyModel& m) {
  const fem::Mesh& me = m.mesh;
  m.cavity = fem::extract_wall_surface(me, m.spec.cavity_set);
  m.cavity_nodes = me.node_set(m.spec.cavity_set);
  m.cavity_z_lo_m = std::numeric_limits<double>::infinity();
  m.cavity_z_hi_m = -m.cavity_z_lo_m;
  for (int v : m.cavity_nodes) {
    m.cavity_z_lo_m = std::min(m.cavity_z_lo_m, me.nodes_m[v].z());
    m.cavity_z_hi_m = std::max(m.cavity_z_hi_m, me.nodes_m[v].z());
  }
  m.cavity_shapes.resize(3 * m.cavity_nodes.size(), m.spec.modes);
  for (std::size_t i = 0; i < m.cavity_nodes.size(); ++i)
    m.cavity_shapes.middleRows(3 * i, 3) = m.basis.shapes_full.middleRows(3 * m.cavity_nodes[i], 3);
}

// Uniform grid over the cavity wall (cell = longest edge), each cell listing the triangles
// whose bounding box meets it, in CSR form: locate_cavity_triangle searches 3x3x3 cells.
void set_cavity_triangle_grid(FlexibleBodyModel& m) {
  const auto& w = m.cavity.wall;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double edge = 0;
  for (const auto& tri : w.triangles)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& a = w.vertices_m[tri[k]];
      lo = lo.cwiseMin(a);
      hi = hi.cwiseMax(a);
      edge = std::max(edge, (a - w.vertices_m[tri[(k + 1) % 3]]).norm());
    }
  m.grid_cell_m = edge;
  m.grid_lo_m = lo - Eigen::Vector3d::Constant(edge);
  for (int k = 0; k < 3; ++k) m.grid_n[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - lo[k] + 2 * edge) / edge)));
  const std::size_t cells = static_cast<std::size_t>(m.grid_n[0]) * m.grid_n[1] * m.grid_n[2];
  std::vector<std::vector<int>> bins(cells);
  for (std::size_t t = 0; t < w.triangles.size(); ++t) {
    Eigen::Vector3d tlo = w.vertices_m[w.triangles[t][0]], thi = tlo;
    for (int k = 1; k < 3; ++k) {
      tlo = tlo.cwiseMin(w.vertices_m[w.triangles[t][k]]);
      thi = thi.cwiseMax(w.vertices_m[w.triangles[t][k]]);
    }
    std::array<int, 3> c0{}, c1{};
    for (int k = 0; k < 3; ++k) {
      c0[k] = std::clamp(static_cast<int>((tlo[k] - m.grid_lo_m[k]) / edge), 0, m.grid_n[k] - 1);
      c1[k] = std::clamp(static_cast<int>((thi[k] - m.grid_lo_m[k]) / edge), 0, m.grid_n[k] - 1);
    }
    for (int i = c0[0]; i <= c1[0]; ++i)
      for (int j = c0[1]; j <= c1[1]; ++j)
        for (int k = c0[2]; k <= c1[2]; ++k)
          bins[(static_cast<std::size_t>(k) * m.grid_n[1] + j) * m.grid_n[0] + i].push_back(static_cast<int>(t));
  }
  m.grid_offset.assign(cells + 1, 0);
  for (std::size_t c = 0; c < cells; ++c) m.grid_offset[c + 1] = m.grid_offset[c] + static_cast<int>(bins[c].size());
  m.grid_triangles.reserve(m.grid_offset.back());
  for (const auto& b : bins) m.grid_triangles.insert(m.grid_triangles.end(), b.begin(), b.end());
}

// Load nodes: the cavity faces' nodes, then the rim, whose nodes are sorted by angle in
// axial bands of one mesh size (the mesh force is spread over the bands equally).
void set_load_nodes(FlexibleBodyModel& m) {
  const fem::Mesh& me = m.mesh;
  m.load_index_of_node.assign(me.node_count(), -1);
  for (const auto& fn : m.cavity.face_nodes)
    for (int k = 0; k < m.cavity.nodes_per_face; ++k) index_of_load_node(m.load_nodes, m.load_index_of_node, fn[k]);
  const std::vector<int>& rim = me.node_set(m.spec.rim_set);
  double rim_r = 0;
  double zlo = std::numeric_limits<double>::infinity(), zhi = -zlo;
  for (int v : rim) {
    rim_r += std::hypot(me.nodes_m[v].x(), me.nodes_m[v].y());
    zlo = std::min(zlo, me.nodes_m[v].z());
    zhi = std::max(zhi, me.nodes_m[v].z());
  }
  m.rim_radius_m = rim_r / static_cast<double>(rim.size());
  const int bands = std::max(1, static_cast<int>(std::lround((zhi - zlo) / m.spec.gear.mesh_size_m)));
  std::vector<std::vector<std::pair<double, int>>> by_band(bands);
  for (int v : rim) {
    const Eigen::Vector3d& xv = me.nodes_m[v];
    const int b = std::clamp(static_cast<int>((xv.z() - zlo) / (zhi - zlo) * bands), 0, bands - 1);
    by_band[b].push_back({std::atan2(xv.y(), xv.x()), index_of_load_node(m.load_nodes, m.load_index_of_node, v)});
  }
  for (auto& b : by_band) {
    if (b.size() < 2) throw fem::MeshError("flexible body: rim set '" + m.spec.rim_set + "' has an axial band with < 2 nodes");
    std::sort(b.begin(), b.end());
    RimBand rb;
    for (const auto& [a, i] : b) {
      rb.angle_rad.push_back(a);
      rb.load_index.push_back(i);
    }
    m.rim_bands.push_back(std::move(rb));
  }
  m.load_shapes.resize(3 * m.load_nodes.size(), m.spec.modes);
  for (std::size_t i = 0; i < m.load_nodes.size(); ++i)
    m.load_shapes.middleRows(3 * i, 3) = m.basis.shapes_full.middleRows(3 * m.load_nodes[i], 3);
}

// Sensor: the nearest node to the given point.
void set_sensor(FlexibleBodyModel& m) {
  const fem::Mesh& me = m.mesh;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t v = 0; v < me.node_count(); ++v) {
    const double d = (me.nodes_m[v] - m.spec.sensor_point_m).squaredNorm();
    if (d < best) {
      best = d;
      m.sensor_node = static_cast<int>(v);
    }
  }
  m.sensor_shapes = m.basis.shapes_full.middleRows(3 * m.sensor_node, 3);
}

// Rigid part of the cavity wall's elastic motion: area-weighted least squares over the
// cavity nodes (each face's area shared equally by its nodes), and what the DEM walls do
// not follow (the tilt about x, y and the deformation).
void set_cavity_rigid_fit(FlexibleBodyModel& m) {
  const fem::Mesh& me = m.mesh;
  std::vector<int> cavity_index(me.node_count(), -1);
  for (std::size_t i = 0; i < m.cavity_nodes.size(); ++i) cavity_index[m.cavity_nodes[i]] = static_cast<int>(i);
  m.cavity_node_weight_m2.assign(m.cavity_nodes.size(), 0.0);
  for (std::size_t t = 0; t < m.cavity.face_nodes.size(); ++t) {
    const auto& tri = m.cavity.wall.triangles[t];
    const auto& wv = m.cavity.wall.vertices_m;
    const double area = 0.5 * (wv[tri[1]] - wv[tri[0]]).cross(wv[tri[2]] - wv[tri[0]]).norm();
    for (int k = 0; k < m.cavity.nodes_per_face; ++k) {
      const int ci = cavity_index[m.cavity.face_nodes[t][k]];
      if (ci >= 0) m.cavity_node_weight_m2[ci] += area / m.cavity.nodes_per_face;
    }
  }
  double wsum = 0;
  m.cavity_centroid_m.setZero();
  for (std::size_t i = 0; i < m.cavity_nodes.size(); ++i) {
    wsum += m.cavity_node_weight_m2[i];
    m.cavity_centroid_m += m.cavity_node_weight_m2[i] * me.nodes_m[m.cavity_nodes[i]];
  }
  if (!(wsum > 0)) throw fem::MeshError("flexible body: cavity set '" + m.spec.cavity_set + "' has no face area");
  m.cavity_centroid_m /= wsum;
  Eigen::Matrix<double, 6, 6> normal = Eigen::Matrix<double, 6, 6>::Zero();
  for (std::size_t i = 0; i < m.cavity_nodes.size(); ++i) {
    const auto g = m.cavity_rigid_influence(me.nodes_m[m.cavity_nodes[i]]);
    normal += m.cavity_node_weight_m2[i] * g.transpose() * g;
  }
  m.cavity_fit_inverse = normal.inverse();
  const Eigen::Index n = m.spec.modes;
  m.cavity_rigid_shapes.resize(6, n);
  for (Eigen::Index r = 0; r < n; ++r) m.cavity_rigid_shapes.col(r) = m.fit_cavity_rigid_motion(m.cavity_shapes.col(r));
  m.cavity_unfollowed_shapes = m.cavity_shapes;
  for (std::size_t i = 0; i < m.cavity_nodes.size(); ++i) {
    const auto g = m.cavity_rigid_influence(me.nodes_m[m.cavity_nodes[i]]);
    Eigen::Matrix<double, 6, Eigen::Dynamic> followed = m.cavity_rigid_shapes;
    followed.row(3).setZero();
    followed.row(4).setZero();
    m.cavity_unfollowed_shapes.middleRows(3 * i, 3) -= g * followed;
  }
}

void check_spec(const FlexibleBodySpec& spec) {
  if (spec.modes < 1) throw std::invalid_argument("flexible body: modes = " + std::to_string(spec.modes) + ": must be >= 1");
  if (!(spec.damping_ratio >= 0))
    throw std::invalid_argument("flexible body: damping_ratio = " + nlohmann::json(spec.damping_ratio).dump() + ": must be >= 0");
  if (spec.shifted_mode != 0 && (spec.shifted_mode < 1 || spec.shifted_mode > spec.modes ||
                                 !(spec.mode_frequency_factor >= 0.5 && spec.mode_frequency_factor <= 2.0)))
    throw std::invalid_argument("flexible body: mode_shift mode " + std::to_string(spec.shifted_mode) + " factor " +
                                nlohmann::json(spec.mode_frequency_factor).dump() + ": needs 1 <= mode <= modes (" +
                                std::to_string(spec.modes) + ") and factor in [0.5, 2]");
  if (spec.shifted_mode != 0 && spec.static_correction)
    throw std::invalid_argument("flexible body: mode_shift with static_correction: the residual flexibility is that "
                                "of the unshifted modes; use one or the other");
  if (spec.static_correction && spec.static_correction_angles < 4)
    throw std::invalid_argument("flexible body: static_correction_angles = " +
                                std::to_string(spec.static_correction_angles) + ": must be >= 4");
  spec.material.check();
}

}  // namespace

std::shared_ptr<const FlexibleBodyModel> build_flexible_body_model(fem::Mesh mesh, const FlexibleBodySpec& spec,
                                                                   const FlexibleBodyProgress& progress) {
  check_spec(spec);
  auto out = std::make_shared<FlexibleBodyModel>();
  FlexibleBodyModel& m = *out;
  m.spec = spec;
  m.mesh = std::move(mesh);
  m.dofs = fem::DofMap::fix_nodes(m.mesh.node_count(), m.mesh.node_set(spec.clamp_set));

  if (progress) progress("assembling K and M (" + std::to_string(m.dofs.free_count()) + " free DOFs)");
  auto t0 = clock_type::now();
  const fem::SystemMatrices sys = fem::assemble(m.mesh, spec.material, m.dofs);
  m.assembly_seconds = seconds_since(t0);

  if (progress) progress("solving the lowest " + std::to_string(spec.modes) + " clamped modes");
  t0 = clock_type::now();
  fem::ModalOptions mo;
  mo.modes = spec.modes;
  const fem::ModalResult modes = fem::solve_modes(sys, m.mesh, mo);
  m.modal_seconds = seconds_since(t0);
  m.basis = fem::ModalBasis::from(modes, m.dofs);
  m.omega_rad_per_s = m.basis.omega_rad_per_s;
  if (spec.shifted_mode != 0) m.omega_rad_per_s[spec.shifted_mode - 1] *= spec.mode_frequency_factor;
  m.zeta = Eigen::VectorXd::Constant(spec.modes, spec.damping_ratio);
  set_hub_participation(m, modes);
  m.body_mass_kg = spec.material.density_kg_per_m3 * fem::volume_m3(m.mesh);
  m.body_inertia_kg_m2 = modes.total_mass[5];

  if (progress) progress("preparing the load mapping");
  set_cavity_wall(m);
  set_cavity_triangle_grid(m);
  set_load_nodes(m);
  set_sensor(m);
  set_cavity_rigid_fit(m);

  if (spec.static_correction) {
    if (progress) progress("static correction at the mesh contact (" + std::to_string(spec.static_correction_angles) +
                           " rim angles)");
    t0 = clock_type::now();
    m.rim_residual_compliance_m_per_n = rim_residual_compliance_samples(m, sys.stiffness, spec.static_correction_angles);
    m.static_correction_seconds = seconds_since(t0);
  }
  return out;
}

Eigen::Matrix2d FlexibleBodyModel::rim_residual_compliance(double angle_rad) const {
  const auto& c = rim_residual_compliance_m_per_n;
  if (c.empty()) return Eigen::Matrix2d::Zero();
  const double n = static_cast<double>(c.size());
  double x = angle_rad / (2 * M_PI) * n;
  x -= n * std::floor(x / n);  // [0, n)
  const std::size_t j = std::min(static_cast<std::size_t>(x), c.size() - 1);
  const double t = x - static_cast<double>(j);
  return (1 - t) * c[j] + t * c[(j + 1) % c.size()];
}

Eigen::Matrix<double, 3, 6> FlexibleBodyModel::cavity_rigid_influence(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d d = x - cavity_centroid_m;
  Eigen::Matrix<double, 3, 6> g;
  g.leftCols<3>().setIdentity();
  g.rightCols<3>() << 0, d.z(), -d.y(),  // theta x d = -[d]x theta
      -d.z(), 0, d.x(),                  //
      d.y(), -d.x(), 0;
  return g;
}

Eigen::Matrix<double, 6, 1> FlexibleBodyModel::fit_cavity_rigid_motion(const Eigen::VectorXd& u) const {
  Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::size_t i = 0; i < cavity_nodes.size(); ++i)
    b += cavity_node_weight_m2[i] * cavity_rigid_influence(mesh.nodes_m[cavity_nodes[i]]).transpose() *
         u.segment<3>(3 * static_cast<Eigen::Index>(i));
  return cavity_fit_inverse * b;
}

int FlexibleBodyModel::locate_cavity_triangle(const Eigen::Vector3d& p, Eigen::Vector3d& closest) const {
  const auto& w = cavity.wall;
  double best = std::numeric_limits<double>::infinity();
  int best_t = -1;
  auto test = [&](int t) {
    const auto& tri = w.triangles[t];
    const Eigen::Vector3d c = closest_point_on_triangle(p, w.vertices_m[tri[0]], w.vertices_m[tri[1]], w.vertices_m[tri[2]]);
    const double d = (c - p).squaredNorm();
    if (d < best) {
      best = d;
      best_t = t;
      closest = c;
    }
  };
  std::array<int, 3> c{};
  bool inside = true;
  for (int k = 0; k < 3; ++k) {
    c[k] = static_cast<int>(std::floor((p[k] - grid_lo_m[k]) / grid_cell_m));
    inside &= c[k] >= 0 && c[k] < grid_n[k];
  }
  if (inside) {
    for (int i = std::max(0, c[0] - 1); i <= std::min(grid_n[0] - 1, c[0] + 1); ++i)
      for (int j = std::max(0, c[1] - 1); j <= std::min(grid_n[1] - 1, c[1] + 1); ++j)
        for (int k = std::max(0, c[2] - 1); k <= std::min(grid_n[2] - 1, c[2] + 1); ++k) {
          const std::size_t cell = (static_cast<std::size_t>(k) * grid_n[1] + j) * grid_n[0] + i;
          for (int q = grid_offset[cell]; q < grid_offset[cell + 1]; ++q) test(grid_triangles[q]);
        }
  }
  // A point farther than one cell from every triangle in reach: search all.
  if (best_t < 0 || best > grid_cell_m * grid_cell_m)
    for (std::size_t t = 0; t < w.triangles.size(); ++t) test(static_cast<int>(t));
  return best_t;
}

void FlexibleBodyModel::add_rim_force(double angle, const Eigen::Vector3d& f, Eigen::VectorXd& load) const {
  std::vector<std::pair<int, double>> w;
  rim_weights(angle, w);
  for (const auto& [i, x] : w) load.segment<3>(3 * i) += x * f;
}

void FlexibleBodyModel::rim_weights(double angle, std::vector<std::pair<int, double>>& out) const {
  out.clear();
  const double share = 1.0 / static_cast<double>(rim_bands.size());
  const double a = std::remainder(angle, 2 * M_PI);  // [-pi, pi]
  for (const RimBand& b : rim_bands) {
    const auto& ang = b.angle_rad;
    const std::size_t n = ang.size();
    // Bracket: ang[hi - 1] <= a < ang[hi], cyclic.
    const std::size_t hi = static_cast<std::size_t>(std::upper_bound(ang.begin(), ang.end(), a) - ang.begin());
    const std::size_t i0 = (hi + n - 1) % n, i1 = hi % n;
    double span = ang[i1] - ang[i0], off = a - ang[i0];
    if (span <= 0) span += 2 * M_PI;
    if (off < 0) off += 2 * M_PI;
    const double t = span > 0 ? std::clamp(off / span, 0.0, 1.0) : 0.0;
    out.push_back({b.load_index[i0], (1 - t) * share});
    out.push_back({b.load_index[i1], t * share});
  }
}

}  // namespace pdrig::sim::coupling
