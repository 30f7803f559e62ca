#pragma once
// Reading a gear pair from the "gear_pair" object of a simulation case (JSON via
// config::Params), in bench units converted at the edge (mm, um, degrees, rpm).
// Schema (docs/sim-case.md):
//   "geometry": {module_mm, driver_teeth, driven_teeth, pressure_angle_deg,
//                face_width_mm, addendum_coefficient[, driver/driven_profile_shift]}
//   "mesh_stiffness": {"model": "iso6336"} | {"model": "rectangular",
//                "mean_n_per_m", "double_to_single"} | {"model": "constant", "mean_n_per_m"}
//   "mesh_damping_ratio": zeta_m, c_m = 2 zeta_m sqrt(k_mean m_eq)
//   "backlash_half_width_um", "transmission_error": [{order, amplitude_um, phase_deg}],
//   "friction_coefficient", "pitch_point_phase",
//   "driver"/"driven": {mass_kg, inertia_kg_m2, bearing_stiffness_n_per_m,
//                bearing_damping_ratio (c_b = 2 zeta_b sqrt(k_b m))},
//   "load_torque_n_m", "motor": {stiffness_n_m_per_rad, damping_n_m_s_per_rad}
// Physics parameters have no silent defaults: every key above is required except the
// profile shifts, pitch_point_phase (0.5) and motor (free driver).

#include "config/params.hpp"
#include "sim/gear/gear_pair_model.hpp"

namespace pdrig::sim::gear {

/// speed_rpm is the driver speed of the run (not part of the gear pair).
GearPairParams load_gear_pair(const config::Params& p, double driver_speed_rpm);

}  // namespace pdrig::sim::gear
