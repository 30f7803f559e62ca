// Out-of-line entry to the shared tangential and rolling part (model in tangential.hpp).
#include "sim/dem/contact/tangential.hpp"

namespace pdrig::sim::dem {

ContactForce finish_tangential_and_rolling(const ContactGeometry& g, ContactHistory& h, double dt_s,
                                           double f_normal_n, double s_t, double c_t) {
  return tangential_and_rolling(g, h, dt_s, f_normal_n, g.v_rel_m_per_s.dot(g.normal), s_t, c_t);
}

}  // namespace pdrig::sim::dem
