#pragma once
// The simulated sensors, sampled from the gear model's state (docs/sim-case.md, "Sensors"):
// the gear-centre acceleration of the sensor gear (x across, y along the line of action,
// z axial: its housing's axial acceleration), the bearing-cap accelerometer in its own axes
// as mounted (GearPairModel::bearing_cap_acceleration), and the force each bearing passes
// to its housing (driver x, y, z, driven x, y, z; model axes). Accelerations come from the
// equations of motion at the sample (dz = rhs(t, z)), not from differences. SI units.
#include <vector>

#include "sim/gear/gear_pair_model.hpp"

namespace pdrig::sim::gear {

struct SensorRecord {
  std::vector<float> gear_centre_xyz;   ///< [m/s^2], interleaved per sample
  std::vector<float> bearing_cap_xyz;   ///< [m/s^2], sensor axes, interleaved
  std::vector<double> bearing_force_n;  ///< [N], 6 per sample

  void reserve(std::size_t samples);
  /// Appends one sample; external_axial_tilt as passed to rhs().
  void push(const GearPairModel& m, int sensor_gear, double t, const Eigen::VectorXd& z, const Eigen::VectorXd& dz,
            const Eigen::Vector3d& external_axial_tilt = Eigen::Vector3d::Zero());
};

}  // namespace pdrig::sim::gear
