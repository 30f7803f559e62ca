#pragma once
// Inline Hertz-Mindlin kernel (model and sources in hertz_mindlin.cpp and tangential.hpp),
// the one implementation behind the registered law and the engine's force loop, which
// calls it directly (no virtual call). Plain scalars (struct P3) rather than Eigen
// temporaries: in the hot loop the mixed packed/scalar code of 3-vectors stalled on
// store forwarding. Written with one root for sqrt(R* d) and one for the damping:
//   S_n = 2 E* sqrt(R* d), S_t = 8 G* sqrt(R* d),
//   4/3 E* sqrt(R*) d^1.5 = 2/3 S_n d,  8/15 E* sqrt(R*) d^2.5 = 4/15 S_n d^2,
//   c_n = -2 sqrt(5/6) beta sqrt(S_n m*),  c_t = c_n sqrt(S_t/S_n) (a pair constant).
// Tangential part and rolling resistance exactly as tangential.hpp (same operations).
#include <cmath>

#include "sim/dem/contact/contact_law.hpp"

namespace pdrig::sim::dem {

/// Scalar 3-vector of the inline kernels.
struct P3 {
  double x, y, z;
};
inline P3 operator+(P3 a, P3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline P3 operator-(P3 a, P3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline P3 operator*(double s, P3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(P3 a, P3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline P3 cross(P3 a, P3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline P3 p3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
inline Vec3 vec3(P3 a) { return Vec3(a.x, a.y, a.z); }

/// One contact: inputs as ContactGeometry (n unit j -> i, overlap > 0, v_rel, w_rel).
struct HmInput {
  P3 normal, v_rel, omega_rel;
  double overlap_m, r_star_m, m_star_kg;
};
/// Results as ContactForce, on body i.
struct HmOutput {
  P3 force_n, rolling_torque_nm;
  double normal_force_n, elastic_energy_j, dissipated_normal_j, dissipated_friction_j, dissipated_rolling_j;
};
/// History as ContactHistory, in scalars.
struct HmHistory {
  P3 tangential_m;
  double tangential_energy_j;
};

[[gnu::always_inline]] inline HmOutput hertz_mindlin_kernel(const HmInput& in, const PairConstants& p,
                                                            HmHistory& h, double dt_s) {
  const double d = in.overlap_m;
  const P3 n = in.normal;
  const double sqrt_rd = std::sqrt(in.r_star_m * d);
  const double s_n = 2.0 * p.e_star_pa * sqrt_rd;
  const double s_t = 8.0 * p.g_star_pa * sqrt_rd;
  constexpr double k_damp = -1.8257418583505538;  // -2 sqrt(5/6)
  const double c_n = k_damp * p.beta * std::sqrt(s_n * in.m_star_kg);
  const double c_t = c_n * p.sqrt_st_over_sn;
  const double v_n = dot(in.v_rel, n);  // < 0 approaching
  const double f_n = (2.0 / 3.0) * s_n * d - c_n * v_n;
  const P3 v_t = in.v_rel - v_n * n;

  // Rotate the stored spring into the current tangent plane, keeping its length.
  P3 xi = h.tangential_m;
  const double len0_sq = dot(xi, xi);
  if (len0_sq > 0) {
    xi = xi - dot(xi, n) * n;
    const double len1_sq = dot(xi, xi);
    if (len1_sq > 0) xi = std::sqrt(len0_sq / len1_sq) * xi;
  }
  xi = xi + dt_s * v_t;

  const double e_before = h.tangential_energy_j;
  P3 f_t = (-s_t) * xi - c_t * v_t;
  const double f_max = p.sliding_friction * std::abs(f_n);
  const double ft_sq = dot(f_t, f_t);
  double e_after;
  if (ft_sq > f_max * f_max) {
    // Slip: the force sits on the Coulomb cone; the spring carries all of it.
    f_t = (f_max / std::sqrt(ft_sq)) * f_t;
    if (s_t > 0) {
      const double inv_st = 1.0 / s_t;
      xi = (-inv_st) * f_t;
      e_after = 0.5 * dot(f_t, f_t) * inv_st;
    } else {
      xi = {0, 0, 0};
      e_after = 0.0;
    }
  } else {
    e_after = 0.5 * s_t * dot(xi, xi);  // = 1/2 |S_t xi|^2 / S_t
  }
  h.tangential_m = xi;
  h.tangential_energy_j = e_after;

  HmOutput out;
  out.force_n = f_n * n + f_t;
  out.normal_force_n = f_n;
  out.rolling_torque_nm = {0, 0, 0};
  out.dissipated_rolling_j = 0;
  const double mu_r = p.rolling_friction;
  if (mu_r > 0) {
    const double w_sq = dot(in.omega_rel, in.omega_rel);
    if (w_sq > 1e-24) {  // |w_rel| > 1e-12 rad/s
      out.rolling_torque_nm = (-(mu_r * in.r_star_m * std::abs(f_n) / std::sqrt(w_sq))) * in.omega_rel;
      out.dissipated_rolling_j = -dot(out.rolling_torque_nm, in.omega_rel) * dt_s;
    }
  }
  out.dissipated_friction_j = -(dot(f_t, v_t) * dt_s) - (e_after - e_before);
  out.dissipated_normal_j = c_n * v_n * v_n * dt_s;
  out.elastic_energy_j = e_after + (4.0 / 15.0) * s_n * d * d;
  return out;
}

/// A batch of particle-particle contacts in structure-of-arrays form, for the engine's
/// force loop: the same arithmetic as hertz_mindlin_kernel() on the geometry the loop
/// derives per pair (the engine's pair loop in engine.cpp), written without branches so
/// the compiler vectorises it across contacts. Every operation is element-wise and in the
/// order of the scalar kernel, so each contact's result has the same bits as the scalar
/// path (vector lanes round like scalars; no contraction into FMA: the library builds
/// with -ffp-contract=off). Inputs: separation d = x_i - x_j (minimum image) and |d|^2,
/// radii, inverse masses, velocities and spins of both bodies, the stored tangential
/// spring and its energy (updated in place), the pair constants. Outputs: force on i,
/// torque on i and on j (contact lever plus rolling), stored elastic energy and the
/// energies dissipated this step. Capacity kCap (L1-resident: about 40 arrays of kCap).
struct HmBatch {
  static constexpr int kCap = 64;
  int n = 0;
  bool any_rolling = false;  // some contact has rolling friction (the rolling part runs)
  int pair[kCap], owner[kCap], partner[kCap];  // engine's bookkeeping (list slot, i, j)
  alignas(64) double dx[kCap], dy[kCap], dz[kCap], dist2[kCap];
  alignas(64) double ri[kCap], rj[kCap], inv_mi[kCap], inv_mj[kCap];
  alignas(64) double vix[kCap], viy[kCap], viz[kCap], vjx[kCap], vjy[kCap], vjz[kCap];
  alignas(64) double wix[kCap], wiy[kCap], wiz[kCap], wjx[kCap], wjy[kCap], wjz[kCap];
  alignas(64) double hx[kCap], hy[kCap], hz[kCap], he[kCap];  // tangential spring [m], its energy [J]
  alignas(64) double e_star[kCap], g_star[kCap], beta[kCap], sq[kCap], mu[kCap], mu_r[kCap];
  alignas(64) double fx[kCap], fy[kCap], fz[kCap];
  alignas(64) double tix[kCap], tiy[kCap], tiz[kCap], tjx[kCap], tjy[kCap], tjz[kCap];
  alignas(64) double e_el[kCap], d_n[kCap], d_f[kCap], d_r[kCap];
};

/// Evaluates b.n contacts of the batch (see HmBatch). Dispatched at load time between a
/// baseline x86-64 build and an x86-64-v3 (AVX2) build of the same source; both give
/// the same bits.
void hertz_mindlin_batch(HmBatch& b, double dt_s);

/// The kernel on the law interface's types.
inline ContactForce hertz_mindlin_force(const ContactGeometry& g, ContactHistory& h, double dt_s) {
  const HmInput in{p3(g.normal), p3(g.v_rel_m_per_s), p3(g.omega_rel_rad_per_s), g.overlap_m, g.r_star_m, g.m_star_kg};
  HmHistory hh{p3(h.tangential_m), h.tangential_energy_j};
  const HmOutput o = hertz_mindlin_kernel(in, *g.pair, hh, dt_s);
  h.tangential_m = vec3(hh.tangential_m);
  h.tangential_energy_j = hh.tangential_energy_j;
  ContactForce f;
  f.force_n = vec3(o.force_n);
  f.rolling_torque_nm = vec3(o.rolling_torque_nm);
  f.normal_force_n = o.normal_force_n;
  f.elastic_energy_j = o.elastic_energy_j;
  f.dissipated_normal_j = o.dissipated_normal_j;
  f.dissipated_friction_j = o.dissipated_friction_j;
  f.dissipated_rolling_j = o.dissipated_rolling_j;
  return f;
}

}  // namespace pdrig::sim::dem
