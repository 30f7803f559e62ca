// Tangential spring-dashpot with Coulomb limit (Mindlin no-slip stiffness, incremental,
// rotated with the contact plane) and constant directional rolling resistance
// M_r = -mu_r R* |F_n| omega_rel/|omega_rel| (PHYSICS.md section 3; Ai et al. 2011, model A).
#include <cmath>

#include "sim/dem/contact/contact_law.hpp"

namespace pdrig::sim::dem {

ContactForce finish_tangential_and_rolling(const ContactGeometry& g, ContactHistory& h, double dt_s,
                                           double f_normal_n, double s_t, double c_t) {
  ContactForce out;
  const Vec3& n = g.normal;
  const Vec3 v_t = g.v_rel_m_per_s - g.v_rel_m_per_s.dot(n) * n;

  // Rotate the stored spring into the current tangent plane, keeping its length.
  Vec3 xi = h.tangential_m;
  const double len0 = xi.norm();
  xi -= xi.dot(n) * n;
  const double len1 = xi.norm();
  if (len1 > 0) xi *= len0 / len1;
  xi += v_t * dt_s;

  const double e_before = h.tangential_energy_j;
  Vec3 f_spring = -s_t * xi;
  const Vec3 f_damp = -c_t * v_t;
  Vec3 f_t = f_spring + f_damp;
  const double f_max = g.pair->sliding_friction * std::abs(f_normal_n);
  const double ft_norm = f_t.norm();
  if (ft_norm > f_max) {
    // Slip: the force sits on the Coulomb cone; the spring carries all of it.
    f_t *= (ft_norm > 0 ? f_max / ft_norm : 0.0);
    f_spring = f_t;
    xi = s_t > 0 ? Vec3(-f_t / s_t) : Vec3::Zero();
  }
  h.tangential_m = xi;
  const double e_after = s_t > 0 ? 0.5 * f_spring.squaredNorm() / s_t : 0.0;
  h.tangential_energy_j = e_after;
  // Work of the tangential force on the relative motion this step: W = F_t . v_t dt.
  // What the spring did not store was dissipated (dashpot, slip, stiffness change).
  const double work = f_t.dot(v_t) * dt_s;
  out.dissipated_friction_j = -work - (e_after - e_before);

  out.force_n = f_normal_n * n + f_t;
  out.normal_force_n = f_normal_n;

  const double mu_r = g.pair->rolling_friction;
  const double w = g.omega_rel_rad_per_s.norm();
  if (mu_r > 0 && w > 1e-12) {
    out.rolling_torque_nm = -(mu_r * g.r_star_m * std::abs(f_normal_n) / w) * g.omega_rel_rad_per_s;
    out.dissipated_rolling_j = -out.rolling_torque_nm.dot(g.omega_rel_rad_per_s) * dt_s;
  }
  out.elastic_energy_j = e_after;
  return out;
}

}  // namespace pdrig::sim::dem
