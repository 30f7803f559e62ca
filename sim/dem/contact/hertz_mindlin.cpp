// Hertz-Mindlin (no-slip) with tangential history and Coulomb limit, damping from the
// restitution coefficient (PHYSICS.md section 3; Tsuji et al. 1992; as LIGGGHTS
// `model hertz tangential history`):
//   S_n = 2 E* sqrt(R* d), S_t = 8 G* sqrt(R* d),
//   F_n = 4/3 E* sqrt(R*) d^1.5 - c_n v_n, c = -2 sqrt(5/6) beta sqrt(S m*).
// No tensile cut-off of the damped normal force (LIGGGHTS default). The arithmetic is in
// hertz_mindlin.hpp, which the engine inlines into its force loop.
#include "sim/dem/contact/hertz_mindlin.hpp"

namespace pdrig::sim::dem {

namespace {

class HertzMindlin final : public ContactLaw {
 public:
  ContactForce evaluate(const ContactGeometry& g, ContactHistory& h, double dt_s) const override {
    return hertz_mindlin_force(g, h, dt_s);
  }
  InlineKernel inline_kernel() const override { return InlineKernel::hertz_mindlin; }
  std::string name() const override { return "hertz_mindlin"; }
};

}  // namespace

std::unique_ptr<ContactLaw> make_hertz_mindlin(const config::Params& params) {
  params.finish();  // no parameters beyond the materials
  return std::make_unique<HertzMindlin>();
}

}  // namespace pdrig::sim::dem
