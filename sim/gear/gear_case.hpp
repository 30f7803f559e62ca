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
//   "load_torque_n_m", "motor": {stiffness_n_m_per_rad, damping_n_m_s_per_rad},
//   "misalignment": {angle_rad, load_offset_m}
// Physics parameters have no silent defaults: every key above is required except the
// profile shifts, pitch_point_phase (0.5), motor (free driver) and misalignment (none).
//
// The case's "housing" object (load_housing; sim/gear/housing.hpp, docs/sim-case.md):
//   "driver"/"driven": {mass_kg, stiffness_n_per_m [x, y, z], damping_ratio [x, y, z]
//                (c_d = 2 zeta_d sqrt(k_d m)), tilt_inertia_kg_m2, tilt_stiffness_n_m_per_rad,
//                tilt_damping_ratio (c_t = 2 zeta_t sqrt(k_t J))},
//   "sensor": {housing ("driver" | "driven"), position_m [x, y, z] from the bearing centre,
//                axes [[sensor x in model axes], [sensor y], [sensor z]], location (text)}

#include "config/params.hpp"
#include "sim/gear/gear_pair_model.hpp"

namespace pdrig::sim::gear {

/// speed_rpm is the driver speed of the run (not part of the gear pair).
GearPairParams load_gear_pair(const config::Params& p, double driver_speed_rpm);

/// Reads the case's "housing" object into g (both housings and the bearing-cap sensor);
/// returns the sensor's location text. Throws ConfigError naming the key.
std::string load_housing(const config::Params& housing, GearPairParams& g);

}  // namespace pdrig::sim::gear
