#pragma once
// Inline Hertz-Mindlin kernel (model and sources in hertz_mindlin.cpp), the scalar
// definition behind the registered law (wall contacts, the generic batch path) that the
// batched kernel (hertz_mindlin_batch, the engine's particle pairs) is tested against bit
// for bit. Written with one root for sqrt(R* d) and one for the damping:
//   S_n = 2 E* sqrt(R* d), S_t = 8 G* sqrt(R* d),
//   4/3 E* sqrt(R*) d^1.5 = 2/3 S_n d,  8/15 E* sqrt(R*) d^2.5 = 4/15 S_n d^2,
//   c_n = -2 sqrt(5/6) beta sqrt(S_n m*),  c_t = c_n sqrt(S_t/S_n) (a pair constant).
// Tangential part and rolling resistance: tangential.hpp.
#include <cmath>

#include "sim/dem/contact/contact_batch.hpp"
#include "sim/dem/contact/tangential.hpp"

namespace pdrig::sim::dem {

/// One contact: inputs as ContactGeometry (n unit j -> i, overlap > 0, v_rel, w_rel).
struct HmInput {
  P3 normal, v_rel, omega_rel;
  double overlap_m, r_star_m, m_star_kg;
};
/// Results as ContactForce, on body i.
struct HmOutput {
  P3 force_n, rolling_torque_nm;
  double normal_force_n, elastic_energy_j, dissipated_normal_j, dissipated_friction_j;
};

/// Hertz-Mindlin normal force with the tangential law and rolling resistance of
/// tangential.hpp.
[[gnu::always_inline]] inline HmOutput hertz_mindlin_kernel(const HmInput& in, const PairConstants& p,
                                                            SpringState& h, double dt_s) {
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
  const TangentialForce t = tangential_force(n, v_t, f_n, s_t, c_t, p.sliding_friction, h, dt_s);
  const P3 m_r = rolling_torque(in.omega_rel, p.rolling_friction, in.r_star_m, f_n);
  HmOutput out;
  out.force_n = f_n * n + t.force_n;
  out.normal_force_n = f_n;
  out.rolling_torque_nm = m_r;
  out.dissipated_friction_j = t.dissipated_friction_j;
  out.dissipated_normal_j = c_n * v_n * v_n * dt_s;
  out.elastic_energy_j = h.tangential_energy_j + (4.0 / 15.0) * s_n * d * d;
  return out;
}

/// The implementations of the batched kernel: `reference`, a loop without branches in
/// plain C++ (built for the baseline instruction set; the compiler vectorises what it can),
/// and explicit SIMD (hertz_mindlin_simd.hpp) with AVX2 (4 lanes) and AVX-512F (8 lanes).
/// All give each contact the bits of the scalar law (tested).
enum class HmTarget { reference, avx2, avx512 };
const char* hm_target_name(HmTarget t);
/// Whether this build has the target: the SIMD ones are built for x86-64 only
/// (sim/dem/CMakeLists.txt, PDRIG_DEM_SIMD); `reference` always.
bool hm_target_built(HmTarget t);
/// Whether this build has the target and this CPU (and its operating system) runs its
/// instructions.
bool hm_target_supported(HmTarget t);
/// The widest supported target, or the one the environment variable PDRIG_DEM_KERNEL names
/// (`reference`, `avx2`, `avx512`: for comparisons; throws naming the value if it is
/// unknown or this CPU lacks it).
HmTarget hm_target_chosen();

/// Evaluates b.n contacts of a batch with the arithmetic of hertz_mindlin_kernel() on the
/// geometry of ContactLaw::evaluate_batch(), every operation element-wise and in the order
/// of the scalar kernel, so each contact's result has the same bits as the scalar law
/// (vector lanes round like scalars; no contraction into FMA: the library builds with
/// -ffp-contract=off). `target` must be supported.
void hertz_mindlin_batch(ContactBatch& b, double dt_s, HmTarget target);
void hertz_mindlin_batch_avx2(ContactBatch& b, double dt_s);    // hertz_mindlin_avx2.cpp (x86-64 builds)
void hertz_mindlin_batch_avx512(ContactBatch& b, double dt_s);  // hertz_mindlin_avx512.cpp (x86-64 builds)

/// The kernel on the law interface's types.
inline ContactForce hertz_mindlin_force(const ContactGeometry& g, ContactHistory& h, double dt_s) {
  const HmInput in{p3(g.normal), p3(g.v_rel_m_per_s), p3(g.omega_rel_rad_per_s), g.overlap_m, g.r_star_m, g.m_star_kg};
  SpringState hh{p3(h.tangential_m), h.tangential_energy_j};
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
  return f;
}

}  // namespace pdrig::sim::dem
