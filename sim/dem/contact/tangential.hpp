#pragma once
// The one tangential contact law of the DEM, with the rolling resistance: every contact
// model combines it with its own normal force (hertz_mindlin.hpp, linear_spring_dashpot.cpp),
// and the batched Hertz-Mindlin kernel (hertz_mindlin.cpp) is checked against it bit for
// bit (tests/unit/sim/dem/test_contact_kernels.cpp).
// Model (docs/model.md section 3; Mindlin no-slip stiffness, incremental, rotated with the
// contact plane; rolling: Ai et al. 2011, model A, M_r = -mu_r R* |F_n| w_rel/|w_rel|):
//   xi <- |xi| (xi - (xi.n) n)/|xi - (xi.n) n| + v_t dt,  F_t = -S_t xi - c_t v_t,
//   |F_t| <= mu |F_n| (on slip the spring carries the capped force: xi = -F_t/S_t).
// Energies: stored 1/2 |F_spring|^2/S_t; dissipated = -(F_t . v_t dt) - change of stored.
// The arithmetic avoids roots and divisions that the formulas do not need (the rotation
// rescale uses one root of |xi0|^2/|xi1|^2; the Coulomb test compares squares; the
// stored energy of a sticking spring is 1/2 S_t |xi|^2): same model, round-off only.
// Plain scalars (struct P3) rather than Eigen temporaries: in the engine's hot loop the
// mixed packed/scalar code of 3-vectors stalled on store forwarding.
// SI units; conventions in contact_law.hpp.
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

/// ContactHistory in scalars.
struct SpringState {
  P3 tangential_m;
  double tangential_energy_j;
};

struct TangentialForce {
  P3 force_n;                    // F_t on body i
  double dissipated_friction_j;  // this step: dashpot, Coulomb slip, stiffness change
};

/// Tangential spring-dashpot with Coulomb limit. `n` unit normal, `v_t` tangential
/// relative velocity (v_rel - (v_rel.n) n), `f_normal_n` the normal force (incl.
/// damping), `s_t`/`c_t` the tangential stiffness [N/m] and damping [N s/m], `mu` the
/// sliding friction. Updates the spring (rotated, incremented, capped on slip).
[[gnu::always_inline]] inline TangentialForce tangential_force(P3 n, P3 v_t, double f_normal_n, double s_t,
                                                               double c_t, double mu, SpringState& h,
                                                               double dt_s) {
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
  const double f_max = mu * std::abs(f_normal_n);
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
  // Work of the tangential force on the relative motion this step: W = F_t . v_t dt.
  // What the spring did not store was dissipated (dashpot, slip, stiffness change).
  return {f_t, -(dot(f_t, v_t) * dt_s) - (e_after - e_before)};
}

/// Constant directional rolling resistance M_r = -mu_r R* |F_n| w_rel/|w_rel| on body i
/// (j receives the negative); none below |w_rel| = 1e-12 rad/s or for mu_r = 0. Its
/// dissipation is not a contact's: the engine books it per particle with the full-step
/// spin (contact_law.hpp, ContactForce::rolling_torque_nm).
[[gnu::always_inline]] inline P3 rolling_torque(P3 omega_rel, double mu_r, double r_star_m, double f_normal_n) {
  if (mu_r > 0) {
    const double w_sq = dot(omega_rel, omega_rel);
    if (w_sq > 1e-24)  // |w_rel| > 1e-12 rad/s
      return (-(mu_r * r_star_m * std::abs(f_normal_n) / std::sqrt(w_sq))) * omega_rel;
  }
  return {0, 0, 0};
}

/// The tangential law and the rolling resistance on the interface's types, for laws that
/// compute their normal force in Eigen: `v_n` = v_rel . n, `f_normal_n` incl. damping.
/// Returns the force (normal + tangential), the rolling torque, the spring's stored
/// energy as elastic_energy_j and the friction dissipation; the caller adds its normal
/// energies.
inline ContactForce tangential_and_rolling(const ContactGeometry& g, ContactHistory& h, double dt_s,
                                           double f_normal_n, double v_n, double s_t, double c_t) {
  const P3 n = p3(g.normal);
  const P3 v_t = p3(g.v_rel_m_per_s) - v_n * n;
  SpringState s{p3(h.tangential_m), h.tangential_energy_j};
  const TangentialForce t = tangential_force(n, v_t, f_normal_n, s_t, c_t, g.pair->sliding_friction, s, dt_s);
  h.tangential_m = vec3(s.tangential_m);
  h.tangential_energy_j = s.tangential_energy_j;
  const P3 m_r = rolling_torque(p3(g.omega_rel_rad_per_s), g.pair->rolling_friction, g.r_star_m, f_normal_n);
  ContactForce out;
  out.force_n = vec3(f_normal_n * n + t.force_n);
  out.normal_force_n = f_normal_n;
  out.rolling_torque_nm = vec3(m_r);
  out.dissipated_friction_j = t.dissipated_friction_j;
  out.elastic_energy_j = s.tangential_energy_j;
  return out;
}

}  // namespace pdrig::sim::dem
