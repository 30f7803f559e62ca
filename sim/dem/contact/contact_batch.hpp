#pragma once
// A batch of particle-particle contacts in structure-of-arrays form: what the engine's
// pair loop hands a contact law (ContactLaw::evaluate_batch) for the pairs it found
// touching, so a law may evaluate many contacts at once (vectorised) and the engine makes
// one call per batch instead of one per contact. SI units, conventions of contact_law.hpp.
// Inputs: separation d = x_i - x_j (minimum image) and |d|^2 (< (r_i + r_j)^2), radii,
// inverse masses, velocities and spins of both bodies, the stored tangential spring and
// its energy (updated in place), the pair's material constants (both as the PairConstants
// and as arrays of its fields, for vector loads). Outputs: force on i, torque on i and on
// j (contact lever plus rolling), the rolling torque on i alone (its work is booked by the
// engine per particle; written only when any_rolling), stored elastic energy and the
// normal and friction energies dissipated this step. Capacity kCap (L1-resident: about 40
// arrays of kCap).
#include "sim/dem/material.hpp"

namespace pdrig::sim::dem {

struct ContactBatch {
  static constexpr int kCap = 64;
  int n = 0;
  bool any_rolling = false;  // some contact has rolling friction (the rolling part runs)
  int pair[kCap], owner[kCap], partner[kCap];  // engine's bookkeeping (list slot, i, j)
  alignas(64) double dx[kCap], dy[kCap], dz[kCap], dist2[kCap];
  alignas(64) double ri[kCap], rj[kCap], inv_mi[kCap], inv_mj[kCap];
  alignas(64) double vix[kCap], viy[kCap], viz[kCap], vjx[kCap], vjy[kCap], vjz[kCap];
  alignas(64) double wix[kCap], wiy[kCap], wiz[kCap], wjx[kCap], wjy[kCap], wjz[kCap];
  alignas(64) double hx[kCap], hy[kCap], hz[kCap], he[kCap];  // tangential spring [m], its energy [J]
  const PairConstants* constants[kCap];
  alignas(64) double e_star[kCap], g_star[kCap], beta[kCap], sq[kCap], mu[kCap], mu_r[kCap];
  alignas(64) double fx[kCap], fy[kCap], fz[kCap];
  alignas(64) double tix[kCap], tiy[kCap], tiz[kCap], tjx[kCap], tjy[kCap], tjz[kCap];
  alignas(64) double rx[kCap], ry[kCap], rz[kCap];  // rolling torque on i (j: the negative)
  alignas(64) double e_el[kCap], d_n[kCap], d_f[kCap];

  /// Contact k's material constants (the pointer and the arrays of its fields).
  void set_constants(int k, const PairConstants& pc) {
    constants[k] = &pc;
    e_star[k] = pc.e_star_pa;
    g_star[k] = pc.g_star_pa;
    beta[k] = pc.beta;
    sq[k] = pc.sqrt_st_over_sn;
    mu[k] = pc.sliding_friction;
    mu_r[k] = pc.rolling_friction;
  }
};

}  // namespace pdrig::sim::dem
