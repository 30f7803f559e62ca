#pragma once
// Inline tangential spring-dashpot with Coulomb limit and constant directional rolling
// resistance, shared by the contact laws and inlined into the engine's force loop.
// Model (PHYSICS.md section 3; Mindlin no-slip stiffness, incremental, rotated with the
// contact plane; rolling: Ai et al. 2011, model A, M_r = -mu_r R* |F_n| w_rel/|w_rel|):
//   xi <- |xi| (xi - (xi.n) n)/|xi - (xi.n) n| + v_t dt,  F_t = -S_t xi - c_t v_t,
//   |F_t| <= mu |F_n| (on slip the spring carries the capped force: xi = -F_t/S_t).
// Energies: stored 1/2 |F_spring|^2/S_t; dissipated = -(F_t . v_t dt) - change of stored.
// The arithmetic avoids roots and divisions that the formulas do not need (the rotation
// rescale uses one root of |xi0|^2/|xi1|^2; the Coulomb test compares squares; the
// stored energy of a sticking spring is 1/2 S_t |xi|^2): same model, round-off only.
// SI units; conventions in contact_law.hpp.
#include <cmath>

#include "sim/dem/contact/contact_law.hpp"

namespace pdrig::sim::dem {

/// `v_n` = v_rel . n (already computed by the normal part).
[[gnu::always_inline]] inline ContactForce tangential_and_rolling(const ContactGeometry& g, ContactHistory& h, double dt_s,
                                           double f_normal_n, double v_n, double s_t, double c_t) {
  ContactForce out;
  const Vec3& n = g.normal;
  const Vec3 v_t = g.v_rel_m_per_s - v_n * n;

  // Rotate the stored spring into the current tangent plane, keeping its length.
  Vec3 xi = h.tangential_m;
  const double len0_sq = xi.squaredNorm();
  if (len0_sq > 0) {
    xi -= xi.dot(n) * n;
    const double len1_sq = xi.squaredNorm();
    if (len1_sq > 0) xi *= std::sqrt(len0_sq / len1_sq);
  }
  xi += v_t * dt_s;

  const double e_before = h.tangential_energy_j;
  Vec3 f_t = -s_t * xi - c_t * v_t;
  const double f_max = g.pair->sliding_friction * std::abs(f_normal_n);
  const double ft_sq = f_t.squaredNorm();
  double e_after;
  if (ft_sq > f_max * f_max) {
    // Slip: the force sits on the Coulomb cone; the spring carries all of it.
    f_t *= f_max / std::sqrt(ft_sq);
    if (s_t > 0) {
      const double inv_st = 1.0 / s_t;
      xi = -inv_st * f_t;
      e_after = 0.5 * f_t.squaredNorm() * inv_st;
    } else {
      xi.setZero();
      e_after = 0.0;
    }
  } else {
    e_after = 0.5 * s_t * xi.squaredNorm();  // = 1/2 |S_t xi|^2 / S_t
  }
  h.tangential_m = xi;
  h.tangential_energy_j = e_after;
  // Work of the tangential force on the relative motion this step: W = F_t . v_t dt.
  // What the spring did not store was dissipated (dashpot, slip, stiffness change).
  out.dissipated_friction_j = -(f_t.dot(v_t) * dt_s) - (e_after - e_before);

  out.force_n = f_normal_n * n + f_t;
  out.normal_force_n = f_normal_n;

  const double mu_r = g.pair->rolling_friction;
  if (mu_r > 0) {
    const double w_sq = g.omega_rel_rad_per_s.squaredNorm();
    if (w_sq > 1e-24) {  // |w_rel| > 1e-12 rad/s
      out.rolling_torque_nm = -(mu_r * g.r_star_m * std::abs(f_normal_n) / std::sqrt(w_sq)) * g.omega_rel_rad_per_s;
      out.dissipated_rolling_j = -out.rolling_torque_nm.dot(g.omega_rel_rad_per_s) * dt_s;
    }
  }
  out.elastic_energy_j = e_after;
  return out;
}

}  // namespace pdrig::sim::dem
