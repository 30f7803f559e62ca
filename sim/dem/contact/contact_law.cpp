// The generic batch evaluation of the contact-law interface (contact_law.hpp): per
// contact the geometry the engine's pair loop derives, then the law's evaluate().
#include "sim/dem/contact/contact_law.hpp"

#include <cmath>

namespace pdrig::sim::dem {

void ContactLaw::evaluate_batch(ContactBatch& b, double dt_s) const {
  for (int k = 0; k < b.n; ++k) {
    const double dist = std::sqrt(b.dist2[k]);
    const double inv_dist = 1.0 / dist;
    const Vec3 n(inv_dist * b.dx[k], inv_dist * b.dy[k], inv_dist * b.dz[k]);
    const double ri = b.ri[k], rj = b.rj[k];
    const double rs = ri + rj;
    const double overlap = rs - dist;
    // The contact point lies -a_i n from i and +a_j n from j.
    const double ai = ri - 0.5 * overlap, aj = rj - 0.5 * overlap;
    const Vec3 wi(b.wix[k], b.wiy[k], b.wiz[k]), wj(b.wjx[k], b.wjy[k], b.wjz[k]);
    ContactGeometry g;
    g.normal = n;
    g.overlap_m = overlap;
    g.v_rel_m_per_s = (Vec3(b.vix[k], b.viy[k], b.viz[k]) - ai * wi.cross(n)) -
                      (Vec3(b.vjx[k], b.vjy[k], b.vjz[k]) + aj * wj.cross(n));
    g.omega_rel_rad_per_s = wi - wj;
    g.r_star_m = ri * rj / rs;
    g.m_star_kg = 1.0 / (b.inv_mi[k] + b.inv_mj[k]);
    g.pair = b.constants[k];
    ContactHistory h{Vec3(b.hx[k], b.hy[k], b.hz[k]), b.he[k]};
    const ContactForce f = evaluate(g, h, dt_s);
    b.hx[k] = h.tangential_m.x(); b.hy[k] = h.tangential_m.y(); b.hz[k] = h.tangential_m.z();
    b.he[k] = h.tangential_energy_j;
    b.fx[k] = f.force_n.x(); b.fy[k] = f.force_n.y(); b.fz[k] = f.force_n.z();
    // T_i = -a_i n x F + M_r, T_j = -a_j n x F - M_r.
    const Vec3 nxf = n.cross(f.force_n);
    const Vec3 ti = -ai * nxf + f.rolling_torque_nm, tj = -aj * nxf - f.rolling_torque_nm;
    b.tix[k] = ti.x(); b.tiy[k] = ti.y(); b.tiz[k] = ti.z();
    b.tjx[k] = tj.x(); b.tjy[k] = tj.y(); b.tjz[k] = tj.z();
    b.e_el[k] = f.elastic_energy_j;
    b.d_n[k] = f.dissipated_normal_j;
    b.d_f[k] = f.dissipated_friction_j;
    b.rx[k] = f.rolling_torque_nm.x(); b.ry[k] = f.rolling_torque_nm.y(); b.rz[k] = f.rolling_torque_nm.z();
  }
}

}  // namespace pdrig::sim::dem
