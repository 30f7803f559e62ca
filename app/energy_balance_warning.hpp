#pragma once
// The warning `pdrig sim` (with output.energy_balance) and `pdrig bed-response` give when
// a run's particle energy balance does not close: the DEM's dissipation book then holds
// energy the trajectory never had (docs/study.md, "Is the 35 W real? Settled": a 7 J burst
// both balances left as residual, a wall contact begun deep in a periodic slice; a step
// far too coarse does the same). The book is first order in the step, so a few per cent of
// residual is its ordinary error; more than a quarter of the booked energy is not.

#include <string>

namespace pdrig::app {

/// The largest |residual| / dissipated a run may leave without a warning.
constexpr double energy_residual_warning_fraction = 0.25;

/// "" when the balance closes (or nothing was dissipated), else a one-line warning naming
/// `what` (the run's label), the residual's share and the step (dt_s, in Rayleigh times
/// rayleigh_s), with what to do.
std::string energy_balance_warning(const std::string& what, double residual_j, double dissipated_j, double dt_s,
                                   double rayleigh_s);

}  // namespace pdrig::app
