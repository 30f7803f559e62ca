#include "sim/gear/sensor_record.hpp"

namespace pdrig::sim::gear {

void SensorRecord::reserve(std::size_t n) {
  gear_centre_xyz.reserve(3 * n);
  bearing_cap_xyz.reserve(3 * n);
  bearing_force_n.reserve(6 * n);
}

void SensorRecord::push(const GearPairModel& m, int sensor_gear, double t, const Eigen::VectorXd& z,
                        const Eigen::VectorXd& dz, const Eigen::Vector3d& ext) {
  const Eigen::Vector3d c = m.gear_centre_acceleration(sensor_gear, dz), b = m.bearing_cap_acceleration(dz);
  for (int i = 0; i < 3; ++i) {
    gear_centre_xyz.push_back(static_cast<float>(c[i]));
    bearing_cap_xyz.push_back(static_cast<float>(b[i]));
  }
  const BearingLoads l = m.bearing_loads(t, z, ext);
  for (int g = 0; g < 2; ++g)
    for (int i = 0; i < 3; ++i) bearing_force_n.push_back(l.force_n[g][i]);
}

}  // namespace pdrig::sim::gear
