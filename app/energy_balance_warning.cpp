#include "app/energy_balance_warning.hpp"

#include <cmath>
#include <cstdio>

namespace pdrig::app {

std::string energy_balance_warning(const std::string& what, double residual_j, double dissipated_j, double dt_s,
                                   double rayleigh_s) {
  if (!(dissipated_j > 0) || !(std::abs(residual_j) > energy_residual_warning_fraction * dissipated_j)) return "";
  char b[512];
  std::snprintf(b, sizeof b,
                "WARNING: %s: the particles' energy balance leaves %.3g %% of the booked dissipation unexplained (more "
                "than %.0f %%): its dissipation and response are not to be trusted; the DEM step %.3g s (%.3g T_R) "
                "may be too coarse for this bed (rerun with a smaller damper.time_step.rayleigh_fraction) or a contact "
                "began deep (docs/dem-config.md, \"The time step at real stiffness\")",
                what.c_str(), 100 * residual_j / dissipated_j, 100 * energy_residual_warning_fraction, dt_s,
                rayleigh_s > 0 ? dt_s / rayleigh_s : 0.0);
  return b;
}

}  // namespace pdrig::app
