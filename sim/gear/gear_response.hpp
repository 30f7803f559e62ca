#pragma once
// Steady-state response of the gear pair alone (no particles): integrates the model
// through a warm-up of whole driver revolutions, then samples the gear-centre
// accelerations [m/s^2] of the chosen gear, the bearing-cap sensor and the bearing forces
// at a fixed output rate, together with the
// mesh force [N] and the dynamic transmission error [m]. Accelerations come from the
// equations of motion at each sample (not differentiated numerically). This is the
// no-particle baseline that the coupled simulation extends.

#include <functional>
#include <vector>

#include "sim/gear/gear_pair_model.hpp"
#include "sim/gear/sensor_record.hpp"

namespace pdrig::sim::gear {

struct GearResponseOptions {
  double sample_rate_hz = 6400;
  double duration_s = 1.28;          ///< recorded, after the warm-up
  double warmup_revolutions = 2;     ///< of the driver, before recording
  int sensor_gear = 1;               ///< 1 = driver, 2 = driven: whose centre is recorded
  double rtol = 1e-7;
};

struct GearResponse {
  double sample_rate_hz = 0;
  SensorRecord sensors;                 ///< gear centre, bearing cap, bearing forces (sensor_record.hpp)
  std::vector<double> mesh_force_n;
  std::vector<double> transmission_error_m;
  std::size_t steps = 0, rejected = 0;
};

/// progress(simulated_s, total_s) after each sample block.
GearResponse simulate_gear_response(const GearPairModel& model, const GearResponseOptions& opt,
                                    const std::function<void(double, double)>& progress = {});

}  // namespace pdrig::sim::gear
