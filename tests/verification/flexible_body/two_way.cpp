// The two-way flexible driver: the body's clamped modes integrated inside the gear ODE
// (GearPairModel::set_flexible_driver, sim/gear/gear_pair_model.hpp; flexible_driver_modes,
// sim/coupling/flexible_gear.hpp). Body: the paper gear's geometry (config/fem/paper-gear.json)
// meshed coarse so that each test runs in seconds; steel 2.1e11 / 0.3 / 7850.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "config/params.hpp"
#include "sim/coupling/coupled_simulation.hpp"
#include "sim/coupling/flexible_gear.hpp"
#include "sim/fem/assembly.hpp"
#include "sim/fem/modal.hpp"
#include "sim/gear/gear_case.hpp"

using namespace pdrig::sim;
using coupling::FlexibleBodyModel;

namespace {

coupling::FlexibleBodySpec paper_spec(int modes, double size_m, const char* element) {
  coupling::FlexibleBodySpec s;
  s.gear = fem::load_gear_body(std::string(PDRIG_SOURCE_DIR) + "/config/fem/paper-gear.json");
  s.gear.mesh_size_m = size_m;
  s.gear.element = std::string(element) == "tet4" ? fem::ElementType::tet4 : fem::ElementType::tet10;
  s.material = {2.1e11, 0.3, 7850};
  s.modes = modes;
  s.damping_ratio = 0.02;
  s.sensor_point_m = {0, 0.15, 0.065};
  return s;
}

Eigen::Vector3d rigid(const Eigen::Vector3d& x, int d) {
  if (d == 0) return Eigen::Vector3d::UnitX();
  if (d == 1) return Eigen::Vector3d::UnitY();
  return {-x.y(), x.x(), 0};
}

gear::GearPairParams quick_pair(double rpm) {
  const auto cas = pdrig::config::Params::load_file(std::string(PDRIG_SOURCE_DIR) + "/config/sim/quick.json");
  return gear::load_gear_pair(cas.child("gear_pair"), rpm);
}

}  // namespace

// What the two checks below compare. Oracle: the whole FE body (no clamp), solved by sim/fem's
// solve_modes (60 modes), with
//  - the bore held rigid in-plane by a penalty kappa (I - Q Q^T) on the bore DOFs (Q an
//    orthonormal basis of the rigid x, y, rot-z motions restricted to them; kappa 1e14 N/m ~
//    1e4 x the bore's own stiffness E h): the reduced model's hub is rigid and has no axial or
//    tilt DOF;
//  - the bearing and the motor as springs on the bore's rigid coordinates a = (x, y, th),
//    a = P u_bore with P = (R_b^T R_b)^-1 R_b^T (the least-squares rigid fit), energy
//    1/2 a^T diag(k, k, k_th) a: exactly the lumped model's bearing (k) and motor (k_th),
//    whatever the (unstructured) spacing of the bore nodes. (An oracle that puts
//    k / n on each bore node is wrong: their centre lies off the axis on this mesh, which couples
//    bearing and rotation, -1.7e5 N/rad against the mesh's 1.4e8: that term, not the
//    reduced model, would put the lowest mode with the mesh in contact 0.6 % below the Ritz value.)
//  - with the mesh in contact, the mesh spring k_m w w^T, w^T u = the rim's displacement
//    along the line of action at the pitch point (the rim nodes and weights that carry the
//    mesh force, FlexibleBodyModel::rim_weights); the driven gear is held (its DOFs are not
//    in the linearisation), k_m constant.
// The reduced model is the monolithic gear model linearised about rest (no transmission
// error, load, damping or friction; backlash 1 mm without the mesh, 0 with it) with M_rr =
// the FE body's R^T M R and the same k, k_th, k_m. It is then the Rayleigh-Ritz reduction of
// the oracle on the basis B = [R (rigid x, y, rot z), Phi (N clamped modes)]: Phi vanishes
// on the bore (no penalty or bearing energy), R carries no strain, the mesh's line-of-action
// displacement is y1 + r_b1 th1 - g^T eta. Three checks follow from that:
//  1. every reduced frequency equals the explicit Ritz projection's (B^T K B, B^T M B from
//     the assembled FE matrices, not from the model's L, g or M_rr) to 1e-4: the remaining
//     difference is the rim lever (interpolated rim nodes against the model's r_b1: 4e-5
//     for this mesh, printed); a wrong M_rr, L, sign or spring placement shows here;
//  2. Ritz bound (Poincare separation): the i-th reduced frequency (all modes, in order) is
//     >= the oracle's i-th, to 1e-6 (the eigensolver's tolerance);
//  3. the six lowest in-plane reduced modes each match an FE mode (mass-weighted MAC > 0.99
//     over its degenerate cluster) within 0.5 % at N = 40 and are no worse than at N = 12;
//     without the mesh: rigid torsion 84 Hz, the lateral pair 307 Hz, the coupled elastic
//     torsion 6275 Hz and lateral pair 6.43 kHz (the hub participation L = Phi^T M R lifts
//     them far above the clamped 2054 / 4352 Hz; 12.5 % off at N = 12). With the mesh, one
//     mode converges slowly: the hub's mesh mode (y and torsion against k_m, 1039 Hz), 7.8 %
//     high at N = 12 and 5.3 % at N = 40. That is the modal truncation's missing static
//     compliance at the contact, c_res = c_FE - sum_r g_r^2 / omega_r^2 (c_FE = w^T K_cl^-1 w
//     of the clamped body by a direct sparse solve): the 8 rim nodes carrying k_m feel a
//     local flexibility that global modes resolve only slowly. The residual-flexibility
//     (static correction) form of the same reduced model, k_m in series with c_res, must
//     then match that FE mode within the same 0.5 %: the 5 % is truncation, not a model error.
// A control with L = 0 (hub and modes uncoupled) must miss by more than 10 % (it misses by a
// factor of 20 without the mesh): the check sees the coupling.
namespace {

struct FeOracle {
  fem::SystemMatrices sys;
  std::array<Eigen::VectorXd, 3> rigid_full;  // R: rigid x, y, rot z over all DOFs
  Eigen::Matrix3d mrr;
  fem::ModalResult modes;
};

// Adds the dense symmetric block `blk` on the full DOFs `dof` to the lower-stored matrix.
void add_dense_lower(fem::SparseMatrix& a, const fem::DofMap& dofs, const std::vector<int>& dof,
                     const Eigen::MatrixXd& blk) {
  std::vector<Eigen::Triplet<double>> trip;
  for (std::size_t i = 0; i < dof.size(); ++i)
    for (std::size_t j = 0; j < dof.size(); ++j) {
      const int ra = dofs.free_of_full[dof[i]], cb = dofs.free_of_full[dof[j]];
      if (ra >= cb && blk(i, j) != 0) trip.emplace_back(ra, cb, blk(i, j));
    }
  fem::SparseMatrix b(a.rows(), a.cols());
  b.setFromTriplets(trip.begin(), trip.end());
  a += b;
}

// The rim's line-of-action (y) DOFs and weights at the pitch point (theta = 0).
std::pair<std::vector<int>, Eigen::VectorXd> mesh_contact(const FlexibleBodyModel& wm, double alpha) {
  std::vector<std::pair<int, double>> w;
  wm.rim_weights(alpha, w);
  std::vector<int> dof;
  Eigen::VectorXd x(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    dof.push_back(3 * wm.load_nodes[w[i].first] + 1);
    x[static_cast<Eigen::Index>(i)] = w[i].second;
  }
  return {dof, x};
}

FeOracle fe_oracle(const fem::Mesh& mesh, const FlexibleBodyModel& wm, double alpha, double k, double kth, double km) {
  FeOracle o;
  const fem::DofMap all = fem::DofMap::fix_nodes(mesh.node_count(), {});
  o.sys = fem::assemble(mesh, paper_spec(3, 0.035, "tet10").material, all);
  if (km > 0) {
    const auto [dof, w] = mesh_contact(wm, alpha);
    add_dense_lower(o.sys.stiffness, all, dof, km * w * w.transpose());
    double lever = 0;
    for (std::size_t i = 0; i < dof.size(); ++i) lever += w[static_cast<Eigen::Index>(i)] * mesh.nodes_m[dof[i] / 3].x();
    const double rb1 = quick_pair(300).geometry.base_radius_m(1);
    std::printf("mesh spring %.3g N/m on %zu rim nodes: lever %.6f m against r_b1 %.6f m (%+.2e)\n", km, dof.size(),
                lever, rb1, lever / rb1 - 1);
  }
  const std::vector<int>& bore = mesh.node_set("bore");
  const int nb = static_cast<int>(bore.size());
  std::vector<int> bore_dof;
  Eigen::MatrixXd rb(3 * nb, 3);
  for (int i = 0; i < nb; ++i)
    for (int d = 0; d < 3; ++d) {
      bore_dof.push_back(3 * bore[i] + d);
      rb.block<3, 1>(3 * i, d) = rigid(mesh.nodes_m[bore[i]], d);
    }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(rb);
  const Eigen::MatrixXd qo = qr.householderQ() * Eigen::MatrixXd::Identity(3 * nb, 3);
  const Eigen::MatrixXd p = (rb.transpose() * rb).ldlt().solve(rb.transpose());  // a = P u_bore
  const Eigen::MatrixXd bearing = p.transpose() * Eigen::Vector3d(k, k, kth).asDiagonal() * p;
  add_dense_lower(o.sys.stiffness, all, bore_dof,
                  1e14 * (Eigen::MatrixXd::Identity(3 * nb, 3 * nb) - qo * qo.transpose()) + bearing);
  fem::ModalOptions mo;
  mo.modes = 60;
  o.modes = fem::solve_modes(o.sys, mesh, mo);
  for (int d = 0; d < 3; ++d) {
    o.rigid_full[d] = Eigen::VectorXd::Zero(3 * mesh.node_count());
    for (std::size_t v = 0; v < mesh.node_count(); ++v) o.rigid_full[d].segment<3>(3 * v) = rigid(mesh.nodes_m[v], d);
  }
  for (int d = 0; d < 3; ++d)
    for (int e = 0; e < 3; ++e) o.mrr(d, e) = o.rigid_full[d].dot(fem::symmetric_product(o.sys.mass, o.rigid_full[e]));
  return o;
}

// Frequencies [rad/s] of the explicit Ritz projection of the oracle on B = [R, Phi], ascending.
Eigen::VectorXd ritz_frequencies(const FeOracle& o, const FlexibleBodyModel& model) {
  const Eigen::Index n = model.basis.shapes_full.cols(), nd = 3 + n;
  Eigen::MatrixXd b(o.rigid_full[0].size(), nd);
  for (int d = 0; d < 3; ++d) b.col(d) = o.rigid_full[d];
  b.rightCols(n) = model.basis.shapes_full;
  Eigen::MatrixXd kb(nd, nd), mb(nd, nd);
  for (Eigen::Index j = 0; j < nd; ++j) {
    kb.col(j) = b.transpose() * fem::symmetric_product(o.sys.stiffness, b.col(j));
    mb.col(j) = b.transpose() * fem::symmetric_product(o.sys.mass, b.col(j));
  }
  const Eigen::MatrixXd ks = 0.5 * (kb + kb.transpose()), ms = 0.5 * (mb + mb.transpose());
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> gs(ks, ms);
  return gs.eigenvalues().cwiseMax(0).cwiseSqrt();
}

// Static compliance [m/N] of the clamped body at the contact, w^T K_cl^-1 w, by a direct solve.
double clamped_contact_compliance(const fem::Mesh& mesh, const FlexibleBodyModel& wm, double alpha) {
  const fem::DofMap dofs = fem::DofMap::fix_nodes(mesh.node_count(), mesh.node_set("bore"));
  const fem::SystemMatrices sys = fem::assemble(mesh, paper_spec(3, 0.035, "tet10").material, dofs);
  const auto [dof, w] = mesh_contact(wm, alpha);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dofs.free_count()));
  for (std::size_t i = 0; i < dof.size(); ++i) f[dofs.free_of_full[dof[i]]] += w[static_cast<Eigen::Index>(i)];
  const Eigen::SimplicialLDLT<fem::SparseMatrix, Eigen::Lower> ldlt(sys.stiffness);
  return f.dot(ldlt.solve(f));
}

struct ReducedModes {
  Eigen::VectorXd omega_rad_per_s;            // ascending
  std::vector<Eigen::VectorXd> shapes;        // (x1, y1, th1, eta)
};

// The monolithic gear model with the flexible driver, linearised about rest (see above).
ReducedModes reduced_modes(const std::shared_ptr<const FlexibleBodyModel>& model, const Eigen::Matrix3d& mrr, double k,
                           double kth, double km, bool coupled) {
  auto gp = quick_pair(300);
  gp.driver.mass_kg = mrr(0, 0);
  gp.driver.inertia_kg_m2 = mrr(2, 2);
  gp.driver.bearing_stiffness_n_per_m = k;
  gp.driver.bearing_damping_n_s_per_m = 0;
  gp.motor_stiffness_n_m_per_rad = kth;
  gp.motor_damping_n_m_s_per_rad = 0;
  gp.backlash_half_m = km > 0 ? 0 : 1e-3;
  if (km > 0) gp.stiffness = gear::MeshStiffness::constant(km);
  gp.transmission_error.clear();
  gp.mesh_damping_n_s_per_m = 0;
  gp.friction_coefficient = 0;
  gp.load_torque_n_m = 0;
  gear::GearPairModel pair(gp);
  auto modes_obj = std::make_shared<gear::FlexibleDriverModes>(
      *coupling::flexible_driver_modes(model, gp.geometry.working_pressure_angle_rad()));
  modes_obj->zeta.setZero();
  if (!coupled) modes_obj->hub_participation.setZero();
  pair.set_flexible_driver(modes_obj);
  // Jacobian of the accelerations by central differences (the right-hand side is linear
  // in each state at this equilibrium: exact to round-off).
  const int n = modes_obj->count(), nd = 3 + n;
  std::vector<int> disp = {gear::x1, gear::y1, gear::th1},
                   acc = {gear::dof_count + gear::x1, gear::dof_count + gear::y1, gear::dof_count + gear::th1};
  for (int i = 0; i < n; ++i) {
    disp.push_back(pair.modal_offset() + i);
    acc.push_back(pair.modal_velocity_offset() + i);
  }
  const Eigen::VectorXd z0 = Eigen::VectorXd::Zero(pair.state_size());
  Eigen::MatrixXd a(nd, nd);
  Eigen::VectorXd dp, dm;
  for (int j = 0; j < nd; ++j) {
    const double eps = j < 2 ? 1e-7 : 1e-6;
    Eigen::VectorXd zp = z0, zm = z0;
    zp[disp[j]] += eps;
    zm[disp[j]] -= eps;
    pair.rhs(0, zp, dp);
    pair.rhs(0, zm, dm);
    for (int i = 0; i < nd; ++i) a(i, j) = (dp[acc[i]] - dm[acc[i]]) / (2 * eps);
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(-a);
  std::vector<std::pair<double, Eigen::VectorXd>> red;
  for (int i = 0; i < nd; ++i) red.push_back({std::sqrt(std::max(0.0, es.eigenvalues()[i].real())),
                                              es.eigenvectors().col(i).real()});
  std::sort(red.begin(), red.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  ReducedModes out;
  out.omega_rad_per_s.resize(nd);
  for (int i = 0; i < nd; ++i) {
    out.omega_rad_per_s[i] = red[i].first;
    out.shapes.push_back(red[i].second);
  }
  return out;
}

// Relative errors of the six lowest in-plane reduced modes against their FE partners.
std::vector<double> in_plane_errors(const ReducedModes& red, const FeOracle& o, const FlexibleBodyModel& model,
                                    const char* label, bool expect_mac) {
  const Eigen::Index n = model.basis.shapes_full.cols();
  std::vector<double> err;
  for (std::size_t i = 0; i < red.shapes.size() && err.size() < 6; ++i) {
    // Expand to the FE DOFs: u = R a + Phi eta. Only in-plane modes (the reduced model has
    // no hub tilt or axial DOF; its out-of-plane clamped modes do not couple to the hub).
    Eigen::VectorXd u = model.basis.shapes_full * red.shapes[i].tail(n);
    for (int d = 0; d < 3; ++d) u += red.shapes[i][d] * o.rigid_full[d];
    double in_plane = 0;
    for (Eigen::Index v = 0; v < u.size() / 3; ++v) in_plane += u.segment<2>(3 * v).squaredNorm();
    if (in_plane < 0.9 * u.squaredNorm()) continue;
    // The FE mode of highest mass-weighted MAC, summed over its (near-)degenerate cluster
    // (the lateral pair: any rotation of it in x-y is an eigenbasis).
    const Eigen::VectorXd mu = fem::symmetric_product(o.sys.mass, u);
    const double uu = u.dot(mu);
    Eigen::VectorXd c(o.modes.shapes.cols());
    for (Eigen::Index j = 0; j < c.size(); ++j) c[j] = std::pow(mu.dot(o.modes.shapes.col(j)), 2) / uu;
    Eigen::Index best_j = 0;
    c.maxCoeff(&best_j);
    const double f = red.omega_rad_per_s[static_cast<Eigen::Index>(i)] / (2 * M_PI), f_fe = o.modes.frequencies_hz[best_j];
    double mac = 0;
    for (Eigen::Index j = 0; j < c.size(); ++j)
      if (std::abs(o.modes.frequencies_hz[j] / f_fe - 1) < 2e-3) mac += c[j];
    err.push_back(f / f_fe - 1);
    std::printf("  N %2ld %s mode %2zu: reduced %8.1f Hz, FE mode %2ld %8.1f Hz (MAC %.4f), error %+.3f %%\n",
                static_cast<long>(n), label, i, f, static_cast<long>(best_j), f_fe, mac, 100 * err.back());
    if (expect_mac) {
      EXPECT_GT(mac, 0.99) << label << " mode " << i;
    }
  }
  EXPECT_EQ(err.size(), 6u);
  return err;
}

// Checks 1 and 2 of the comment above for one basis size; returns the model.
std::shared_ptr<const FlexibleBodyModel> check_ritz(const fem::Mesh& mesh, const FeOracle& o, int modes, double k,
                                                    double kth, double km, ReducedModes& red) {
  auto model = coupling::build_flexible_body_model(mesh, paper_spec(modes, 0.035, "tet10"));
  red = reduced_modes(model, o.mrr, k, kth, km, true);
  const Eigen::VectorXd ritz = ritz_frequencies(o, *model);
  double worst_projection = 0, worst_bound = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < ritz.size(); ++i) {
    worst_projection = std::max(worst_projection, std::abs(red.omega_rad_per_s[i] / ritz[i] - 1));
    if (i < o.modes.frequencies_hz.size())
      worst_bound = std::min(worst_bound, red.omega_rad_per_s[i] / (2 * M_PI * o.modes.frequencies_hz[i]) - 1);
  }
  std::printf("N %d: reduced against the explicit Ritz projection: worst %.2e; against the FE body in order: lowest "
              "margin %+.2e\n", modes, worst_projection, worst_bound);
  EXPECT_LT(worst_projection, 1e-4) << "the reduced model is not the Ritz projection of the FE body";
  EXPECT_GT(worst_bound, -1e-6) << "a Ritz frequency fell below the FE body's";
  return model;
}

// The spec of a 3-mode `flexible_body` object of the paper gear with `extra` keys appended
// (`, "key": value`), as a case file gives it.
coupling::FlexibleBodySpec spec_of(const std::string& extra) {
  const std::string text = R"({"gear": "paper-gear.json", "material": {"youngs_modulus_pa": 2.1e11,
      "poisson_ratio": 0.3, "density_kg_per_m3": 7850}, "modes": 3, "damping_ratio": 0.02,
      "sensor_point_m": [0, 0.15, 0.065])" + extra + "}";
  return coupling::flexible_body_spec_from_params(pdrig::config::Params::from_json(nlohmann::json::parse(text), "case"),
                                                  std::string(PDRIG_SOURCE_DIR) + "/config/fem");
}

}  // namespace

static void compare_with_fe_body(double km) {
  const auto spec = paper_spec(24, 0.035, "tet10");
  const fem::Mesh mesh = fem::make_gear_body_mesh(spec.gear);
  const auto weights_model = coupling::build_flexible_body_model(mesh, paper_spec(3, 0.035, "tet10"));
  const double alpha = quick_pair(300).geometry.working_pressure_angle_rad();
  const double k = 2e8, kth = 1.8e5;  // soft bearings: the elastic modes are nearly free-free
  const FeOracle o = fe_oracle(mesh, *weights_model, alpha, k, kth, km);
  // The lumped model's M_rr is diagonal: the (unstructured) mesh's centre of mass must lie on
  // the axis to within 1e-5 of the radius of gyration, its x and y masses agree to 1e-6.
  const double cross = std::hypot(o.mrr(0, 2), o.mrr(1, 2)) / std::sqrt(o.mrr(0, 0) * o.mrr(2, 2));
  ASSERT_LT(cross, 1e-5) << "centre-of-mass offset; M_rr should be diagonal, as the lumped model assumes";
  ASSERT_LT(std::abs(o.mrr(0, 1)) + std::abs(o.mrr(0, 0) - o.mrr(1, 1)), 1e-6 * o.mrr(0, 0));
  std::printf("FE body: mass %.3f kg, inertia %.5f kg m^2; k %.3g N/m, k_th %.4g N m/rad\n", o.mrr(0, 0), o.mrr(2, 2), k,
              kth);
  ReducedModes r12, r40;
  const auto m12 = check_ritz(mesh, o, 12, k, kth, km, r12);
  const auto m40 = check_ritz(mesh, o, 40, k, kth, km, r40);
  const auto e12 = in_plane_errors(r12, o, *m12, "coupled", false);
  const auto e40 = in_plane_errors(r40, o, *m40, "coupled", true);
  const auto e0 = in_plane_errors(reduced_modes(m40, o.mrr, k, kth, km, false), o, *m40, "L = 0  ", false);
  std::vector<double> ec = e40;
  if (km > 0) {  // the residual-flexibility form (comment above)
    Eigen::VectorXd g(m40->omega_rad_per_s.size());
    coupling::flexible_driver_modes(m40, alpha)->mesh_modal_force_per_n(0, g);
    const double c_fe = clamped_contact_compliance(mesh, *weights_model, alpha);
    const double c_modal = (g.array() / m40->omega_rad_per_s.array()).square().sum();
    const double k_series = 1 / (1 / km + c_fe - c_modal);
    std::printf("contact compliance of the clamped body: FE %.4g m/N, 40 modes %.4g m/N (residual %.1f %% of 1/k_m)\n",
                c_fe, c_modal, 100 * (c_fe - c_modal) * km);
    EXPECT_GT(c_fe, c_modal) << "modal truncation can only miss compliance";
    ec = in_plane_errors(reduced_modes(m40, o.mrr, k, kth, k_series, true), o, *m40, "c_res  ", false);
    // The model's own static correction (FlexibleBodySpec::static_correction, 360 rim angles):
    // its residual along the line of action against the direct solve above (the contact at
    // the 20 degree working pressure angle is sample 20, so they agree to round-off, 1e-9;
    // the interpolation between samples is checked below), and the coupled modes with k_m
    // unchanged: the slow mesh mode must land on the FE body's as the series form above does
    // (+0.011 %; 5e-4 leaves room for the eigensolvers' 1e-6 and is 100 x below the 5.2 % the
    // correction removes), the other modes keep their 0.5 %.
    auto spec_c = paper_spec(40, 0.035, "tet10");
    spec_c.static_correction = true;
    const auto m40c = coupling::build_flexible_body_model(mesh, spec_c);
    const double c_model = coupling::flexible_driver_modes(m40c, alpha)->mesh_residual_compliance_m_per_n(0);
    std::printf("static correction: %.4g m/N at the contact (direct %.4g m/N, %+.2e), %d angles in %.2f s\n", c_model,
                c_fe - c_modal, c_model / (c_fe - c_modal) - 1, spec_c.static_correction_angles,
                m40c->static_correction_seconds);
    EXPECT_NEAR(c_model, c_fe - c_modal, 1e-9 * (c_fe - c_modal));
    const auto es = in_plane_errors(reduced_modes(m40c, o.mrr, k, kth, km, true), o, *m40c, "static ", true);
    for (int i = 0; i < 6; ++i) {
      EXPECT_LT(std::abs(es[i]), 0.005) << "static correction, mode " << i;
      if (std::abs(e40[i]) > 0.01) {
        EXPECT_LT(std::abs(es[i]), 5e-4) << "static correction, mesh mode " << i;
      }
    }
  }
  double worst0 = 0;
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT(std::abs(ec[i]), 0.005) << "mode " << i;
    if (km == 0) {
      EXPECT_LT(std::abs(e40[i]), 0.005) << "mode " << i;
    }
    EXPECT_LE(std::abs(e40[i]), std::abs(e12[i]) + 1e-4) << "mode " << i;
    worst0 = std::max(worst0, std::abs(e0[i]));
  }
  EXPECT_GT(worst0, 0.1) << "without the hub participation the model should miss the coupled modes";
}

TEST(FlexibleTwoWay, linearised_hub_and_modes_match_the_fe_body_on_bearing_springs) { compare_with_fe_body(0); }

TEST(FlexibleTwoWay, linearised_hub_and_modes_match_the_fe_body_with_the_mesh_in_contact) { compare_with_fe_body(1e9); }

// The quick case's gear pair (config/sim/quick.json gear_pair, 300 rpm, mesh 150 Hz) with
// the paper gear body (coarse Tet4 30 mm, 12 modes, zeta 0.02) two-way, no particles,
// 1 mesh period of warm-up and 6 recorded. Stability: the driver-centre acceleration stays
// finite and its RMS is within 0.5-2x the rigid run's (the one-way run, whose response is
// the rigid one): the body's lowest coupled modes sit well above the mesh harmonics that
// dominate the response, so it may change the response moderately but cannot multiply it
// unless the coupling is unstable (the staggered feedback diverged by orders of magnitude
// within a few mesh periods). Energy: over the recorded stretch the driver's energy change
// (from the states) equals work in - modal damping + rotation work (integrated as extra
// states; GearPairModel top comment), an identity of the monolithic equations that fails
// for any inconsistency of the elimination (e.g. a missing L^T term). Both sides come from
// the same adaptive integration (rtol 1e-7), so they agree to ~1e-7 per step times a few
// thousand steps: 1e-4 of the energy flows' scale is the tolerance.
TEST(FlexibleTwoWay, quick_pair_two_way_is_stable_and_its_energy_closes) {
  const auto model = coupling::build_flexible_body_model(paper_spec(12, 0.03, "tet4"));
  const auto gp = quick_pair(300);
  coupling::CoupledOptions co;
  co.coupling_interval_s = 1.0 / 6400 / 4;
  co.sample_rate_hz = 6400;
  co.warmup_s = 1.0 / 150;
  co.duration_s = 6.0 / 150;
  coupling::FlexibleGearOptions o;
  o.coupling_interval_s = co.coupling_interval_s;
  o.pressure_angle_rad = gp.geometry.working_pressure_angle_rad();
  auto rms = [](const std::vector<float>& a) {
    double s = 0;
    for (std::size_t i = 0; i < a.size(); i += 3) s += double(a[i]) * a[i] + double(a[i + 1]) * a[i + 1];
    return std::sqrt(s / (a.size() / 3));
  };
  const gear::GearPairModel rigid_pair(gp);
  coupling::FlexibleGear one_way(model, nullptr, o);
  const auto r1 = coupling::run_coupled(rigid_pair, one_way, co);

  gear::GearPairModel pair(gp);
  pair.set_flexible_driver(coupling::flexible_driver_modes(model, o.pressure_angle_rad));
  o.coupling = coupling::FlexibleCoupling::two_way;
  coupling::FlexibleGear two_way(model, nullptr, o);
  const auto r2 = coupling::run_coupled(pair, two_way, co);
  ASSERT_EQ(r1.sensors.of(pdrig::config::sim_gear_centre_sensor).xyz.size(), r2.sensors.of(pdrig::config::sim_gear_centre_sensor).xyz.size());
  for (float a : r2.sensors.of(pdrig::config::sim_gear_centre_sensor).xyz) ASSERT_TRUE(std::isfinite(a));
  const double rms1 = rms(r1.sensors.of(pdrig::config::sim_gear_centre_sensor).xyz), rms2 = rms(r2.sensors.of(pdrig::config::sim_gear_centre_sensor).xyz);
  std::printf("driver centre RMS: rigid/one-way %.4g m/s^2, two-way %.4g m/s^2 (ratio %.3f); lumped driver %.1f kg "
              "%.3f kg m^2, FE body %.1f kg %.3f kg m^2\n",
              rms1, rms2, rms2 / rms1, gp.driver.mass_kg, gp.driver.inertia_kg_m2, model->body_mass_kg,
              model->body_inertia_kg_m2);
  EXPECT_GT(rms2, 0.5 * rms1);
  EXPECT_LT(rms2, 2.0 * rms1);
  const double lhs = r2.driver_energy_change_j,
               rhs = r2.driver_work_in_j - r2.driver_modal_damping_j + r2.driver_rotation_work_j;
  const double scale = std::abs(r2.driver_work_in_j) + r2.driver_modal_damping_j + std::abs(r2.driver_rotation_work_j) +
                       std::abs(r2.driver_energy_change_j);
  std::printf("driver energy: change %.6g J = in %.6g - damping %.6g + rotation %.6g J (residual %.3g of %.3g)\n", lhs,
              r2.driver_work_in_j, r2.driver_modal_damping_j, r2.driver_rotation_work_j, lhs - rhs, scale);
  EXPECT_GT(r2.driver_modal_damping_j, 0);
  EXPECT_NEAR(lhs, rhs, 1e-4 * scale);
  // The body's reports come from the gear state.
  EXPECT_GT(two_way.cavity_displacement_peak_m(), 0);
  EXPECT_GT(two_way.modal_dissipated_j(), 0);
}

// Two-way needs the gear model's flexible driver: a FlexibleGear set to two_way on a rigid
// gear model must refuse with an error that names the missing call.
TEST(FlexibleTwoWay, two_way_without_the_gear_models_modes_is_refused) {
  const auto model = coupling::build_flexible_body_model(paper_spec(3, 0.04, "tet4"));
  const gear::GearPairModel pair(quick_pair(300));
  coupling::CoupledOptions co;
  co.coupling_interval_s = 1.0 / 6400;
  co.sample_rate_hz = 6400;
  co.duration_s = 1.0 / 640;
  coupling::FlexibleGearOptions o;
  o.coupling_interval_s = co.coupling_interval_s;
  o.coupling = coupling::FlexibleCoupling::two_way;
  coupling::FlexibleGear body(model, nullptr, o);
  try {
    coupling::run_coupled(pair, body, co);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("set_flexible_driver"), std::string::npos) << e.what();
  }
  // And a lumped driver lighter than the modes' effective mass is rejected.
  auto gp = quick_pair(300);
  gp.driver.inertia_kg_m2 = 0.01;
  gear::GearPairModel light(gp);
  EXPECT_THROW(light.set_flexible_driver(coupling::flexible_driver_modes(model, 0.35)), std::invalid_argument);
}

// The JSON default is two way (docs/flexible-body.md, "coupling"); "one_way" stays available
// and the former "feedback" key is refused with a pointer to "coupling".
TEST(FlexibleTwoWay, two_way_is_the_json_default) {
  EXPECT_TRUE(spec_of("").two_way);
  EXPECT_TRUE(spec_of(R"(, "coupling": "two_way")").two_way);
  EXPECT_FALSE(spec_of(R"(, "coupling": "one_way")").two_way);
  EXPECT_THROW(spec_of(R"(, "feedback": true)"), pdrig::config::ConfigError);
  // The static correction is off unless asked for, and only two way.
  EXPECT_FALSE(spec_of("").static_correction);
  EXPECT_TRUE(spec_of(R"(, "static_correction": "mesh_contact")").static_correction);
  EXPECT_THROW(spec_of(R"(, "coupling": "one_way", "static_correction": "mesh_contact")"), pdrig::config::ConfigError);
  EXPECT_THROW(spec_of(R"(, "static_correction": "yes")"), pdrig::config::ConfigError);
}

// "mode_shift" (issue 23's control): kept mode k at f times its frequency, every other
// mode, shape and participation as without it; its modal stiffness is then f^2 times, so
// the body's free vibration in that mode has the period 2 pi / (f w_k sqrt(1 - zeta^2)),
// checked on the modal integrator the gear model runs (ModalIntegrator, the model's
// omega and zeta): the mode's free decay from q = 1, period from its zero crossings over
// 20 cycles at 400 steps per period, 1e-4 relative (the integrator's phase error at that
// step is below 1e-5). Bad values name the key.
TEST(FlexibleTwoWay, a_shifted_mode_vibrates_at_the_shifted_frequency_and_the_others_do_not_move) {
  auto spec = paper_spec(6, 0.04, "tet4");
  const fem::Mesh mesh = fem::make_gear_body_mesh(spec.gear);
  const auto plain = coupling::build_flexible_body_model(mesh, spec);
  spec.shifted_mode = 3;
  spec.mode_frequency_factor = 1.1;
  const auto shifted = coupling::build_flexible_body_model(mesh, spec);
  for (int r = 0; r < 6; ++r) {
    const double expect = plain->omega_rad_per_s[r] * (r == 2 ? 1.1 : 1.0);
    EXPECT_NEAR(shifted->omega_rad_per_s[r], expect, 1e-12 * expect) << "mode " << r + 1;
  }
  EXPECT_EQ((shifted->basis.shapes_full - plain->basis.shapes_full).norm(), 0.0);
  const double w = shifted->omega_rad_per_s[2], zeta = shifted->zeta[2];
  const double period = 2 * M_PI / (w * std::sqrt(1 - zeta * zeta));
  fem::ModalIntegrator integ(shifted->omega_rad_per_s, shifted->zeta, period / 400);
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(6);
  q0[2] = 1;
  integ.set_state(q0, Eigen::VectorXd::Zero(6));
  std::vector<double> crossings;
  double prev = 1;
  for (int k = 1; k <= 400 * 20 + 200; ++k) {
    integ.step(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6));
    const double q = integ.q()[2];
    if ((q < 0) != (prev < 0)) crossings.push_back((k - q / (q - prev)) * period / 400);
    prev = q;
  }
  ASSERT_GE(crossings.size(), 41u);
  const double measured = (crossings[40] - crossings[0]) / 20;
  EXPECT_NEAR(measured, period, 1e-4 * period);

  EXPECT_EQ(spec_of("").shifted_mode, 0);
  EXPECT_EQ(spec_of(R"(, "mode_shift": {"mode": 2, "factor": 0.9})").shifted_mode, 2);
  for (const char* bad : {R"(, "mode_shift": {"mode": 4, "factor": 1.1})", R"(, "mode_shift": {"mode": 1, "factor": 3})",
                          R"(, "mode_shift": {"mode": 1})", R"(, "mode_shift": {"mode": 1, "factor": 1.1, "x": 1})"}) {
    try {
      spec_of(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const pdrig::config::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("mode_shift"), std::string::npos) << e.what();
    }
  }
}

// The static correction's samples are the residual flexibility of the kept modes at the
// contact (FlexibleBodyModel::rim_residual_compliance_m_per_n; MacNeal, Computers &
// Structures 1, 1971: the static compliance less the kept modes' part, sum_r g_r g_r^T /
// omega_r^2 over the omitted modes):
//  - each 2 x 2 sample equals W^T K^-1 W - (Phi^T W)^T Omega^-2 (Phi^T W) with K^-1 by an
//    independent direct solve (Eigen's SimplicialLDLT, not the model's CHOLMOD) and Phi^T W
//    from the full shapes; both are exact up to round-off: 1e-9 of the sample;
//  - it is positive semi-definite and shrinks as modes are added (every omitted mode adds
//    g_r g_r^T / omega_r^2 >= 0): 6 modes' residual - 12 modes' is PSD;
//  - between samples it is interpolated linearly (periodic): the midpoint is the mean.
TEST(FlexibleTwoWay, static_correction_is_the_static_compliance_less_the_kept_modes) {
  auto spec = paper_spec(6, 0.04, "tet4");
  spec.static_correction = true;
  spec.static_correction_angles = 8;
  const fem::Mesh mesh = fem::make_gear_body_mesh(spec.gear);
  const auto m6 = coupling::build_flexible_body_model(mesh, spec);
  spec.modes = 12;
  const auto m12 = coupling::build_flexible_body_model(mesh, spec);
  ASSERT_EQ(m6->rim_residual_compliance_m_per_n.size(), 8u);
  const fem::SystemMatrices sys = fem::assemble(mesh, spec.material, m6->dofs);
  const Eigen::SimplicialLDLT<fem::SparseMatrix, Eigen::Lower> ldlt(sys.stiffness);
  double worst = 0;
  for (int j = 0; j < 8; ++j) {
    std::vector<std::pair<int, double>> w;
    m6->rim_weights(2 * M_PI * j / 8, w);
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m6->dofs.free_count()), 2);
    Eigen::MatrixXd ff = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(m6->dofs.full_count()), 2);
    for (const auto& [i, x] : w)
      for (int a = 0; a < 2; ++a) {
        f(m6->dofs.free_of_full[3 * m6->load_nodes[i] + a], a) += x;
        ff(3 * m6->load_nodes[i] + a, a) += x;
      }
    const Eigen::MatrixXd u = ldlt.solve(f);
    const Eigen::MatrixXd g = m6->basis.shapes_full.transpose() * ff;
    const Eigen::Matrix2d expect =
        f.transpose() * u - g.transpose() * m6->omega_rad_per_s.array().square().inverse().matrix().asDiagonal() * g;
    const Eigen::Matrix2d& got = m6->rim_residual_compliance_m_per_n[j];
    worst = std::max(worst, (got - 0.5 * (expect + expect.transpose())).norm() / expect.norm());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> psd(got), shrink(got - m12->rim_residual_compliance_m_per_n[j]);
    EXPECT_GT(psd.eigenvalues().minCoeff(), -1e-9 * got.norm()) << "sample " << j;
    EXPECT_GT(shrink.eigenvalues().minCoeff(), -1e-9 * got.norm()) << "sample " << j;
    EXPECT_GT(got.trace(), m12->rim_residual_compliance_m_per_n[j].trace()) << "sample " << j;
  }
  std::printf("static correction samples against the direct solve: worst relative difference %.2e\n", worst);
  EXPECT_LT(worst, 1e-9);
  const auto& c = m6->rim_residual_compliance_m_per_n;
  EXPECT_LT((m6->rim_residual_compliance(2 * M_PI * 2.5 / 8) - 0.5 * (c[2] + c[3])).norm(), 1e-12 * c[2].norm());
  EXPECT_LT((m6->rim_residual_compliance(2 * M_PI * 7.5 / 8) - 0.5 * (c[7] + c[0])).norm(), 1e-12 * c[7].norm());
  EXPECT_LT((m6->rim_residual_compliance(-2 * M_PI * 0.5 / 8) - 0.5 * (c[7] + c[0])).norm(), 1e-12 * c[7].norm());
  // Without the option the model carries none and the gear model's mesh is unchanged.
  spec.static_correction = false;
  spec.modes = 3;
  const auto plain = coupling::build_flexible_body_model(mesh, spec);
  EXPECT_TRUE(plain->rim_residual_compliance_m_per_n.empty());
  EXPECT_FALSE(coupling::flexible_driver_modes(plain, 0.35)->mesh_residual_compliance_m_per_n);
}
