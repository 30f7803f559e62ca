#include "sim/gear/housing.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace pdrig::sim::gear {

void LumpedHousing::accelerations(const double* q, const double* v, const Eigen::Vector3d& f,
                                  const Eigen::Vector2d& m, double* a) const {
  if (!present) {
    for (int i = 0; i < housing_dofs; ++i) a[i] = 0;
    return;
  }
  for (int d = 0; d < 3; ++d) a[d] = (f[d] - damping_n_s_per_m[d] * v[d] - stiffness_n_per_m[d] * q[d]) / mass_kg;
  for (int j = 0; j < 2; ++j)
    a[3 + j] = (m[j] - tilt_damping_n_m_s_per_rad * v[3 + j] - tilt_stiffness_n_m_per_rad * q[3 + j]) /
               tilt_inertia_kg_m2;
}

void LumpedHousing::validate(const char* what) const {
  if (!present) return;
  auto positive = [&](double x, const char* name) {
    if (!(std::isfinite(x) && x > 0))
      throw std::invalid_argument(std::string(what) + "." + name + " = " + std::to_string(x) + ": must be > 0");
  };
  auto nonnegative = [&](double x, const char* name) {
    if (!(std::isfinite(x) && x >= 0))
      throw std::invalid_argument(std::string(what) + "." + name + " = " + std::to_string(x) + ": must be >= 0");
  };
  positive(mass_kg, "mass_kg");
  for (int d = 0; d < 3; ++d) {
    positive(stiffness_n_per_m[d], "stiffness_n_per_m");
    nonnegative(damping_n_s_per_m[d], "damping");
  }
  positive(tilt_inertia_kg_m2, "tilt_inertia_kg_m2");
  positive(tilt_stiffness_n_m_per_rad, "tilt_stiffness_n_m_per_rad");
  nonnegative(tilt_damping_n_m_s_per_rad, "tilt damping");
}

Eigen::Vector3d housing_point_acceleration(const double* a, const Eigen::Vector3d& r) {
  const Eigen::Vector3d u(a[0], a[1], a[2]), phi(a[3], a[4], 0);
  return u + phi.cross(r);
}

}  // namespace pdrig::sim::gear
