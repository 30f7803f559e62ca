// Hertz-Mindlin (no-slip) with tangential history and Coulomb limit, damping from the
// restitution coefficient (PHYSICS.md section 3; Tsuji et al. 1992; as LIGGGHTS
// `model hertz tangential history`):
//   S_n = 2 E* sqrt(R* d), S_t = 8 G* sqrt(R* d),
//   F_n = 4/3 E* sqrt(R*) d^1.5 - c_n v_n, c = -2 sqrt(5/6) beta sqrt(S m*).
// No tensile cut-off of the damped normal force (LIGGGHTS default).
#include "sim/dem/contact/contact_law.hpp"
#include "sim/dem/contact/kernels.hpp"

namespace pdrig::sim::dem {

namespace {

class HertzMindlin final : public ContactLaw {
 public:
  ContactForce evaluate(const ContactGeometry& g, ContactHistory& h, double dt_s) const override {
    const PairConstants& p = *g.pair;
    const double d = g.overlap_m;
    const double s_n = hertz_normal_stiffness_n_per_m(p.e_star_pa, g.r_star_m, d);
    const double s_t = mindlin_tangential_stiffness_n_per_m(p.g_star_pa, g.r_star_m, d);
    const double c_n = hertz_damping_n_s_per_m(p.beta, s_n, g.m_star_kg);
    const double c_t = hertz_damping_n_s_per_m(p.beta, s_t, g.m_star_kg);
    const double v_n = g.v_rel_m_per_s.dot(g.normal);  // < 0 approaching
    const double f_n = hertz_normal_force_n(p.e_star_pa, g.r_star_m, d) - c_n * v_n;
    ContactForce f = finish_tangential_and_rolling(g, h, dt_s, f_n, s_t, c_t);
    f.dissipated_normal_j = c_n * v_n * v_n * dt_s;
    f.elastic_energy_j += hertz_elastic_energy_j(p.e_star_pa, g.r_star_m, d);
    return f;
  }
  std::string name() const override { return "hertz_mindlin"; }
};

}  // namespace

std::unique_ptr<ContactLaw> make_hertz_mindlin(const config::Params& params) {
  params.finish();  // no parameters beyond the materials
  return std::make_unique<HertzMindlin>();
}

}  // namespace pdrig::sim::dem
