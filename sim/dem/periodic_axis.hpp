#pragma once
// The optional periodic axis of the DEM box: z on [lo_m, hi_m) (EngineOptions
// periodic_z). One definition of each wrap the engine needs: positions back into the box
// after a drift, separations to their minimum image, and cell indices around the axis.
#include <cmath>

#include "sim/dem/vec3.hpp"

namespace pdrig::sim::dem {

struct PeriodicAxis {
  bool on = false;
  double lo_m = 0, hi_m = 0, length_m = 0;  // length_m = hi_m - lo_m

  PeriodicAxis() = default;
  PeriodicAxis(bool periodic, double lo, double hi) : on(periodic), lo_m(lo), hi_m(hi), length_m(hi - lo) {}

  /// A coordinate moved back into [lo, hi) (unchanged when inside or off).
  double wrap_position(double z) const {
    if (on && (z < lo_m || z >= hi_m)) z -= length_m * std::floor((z - lo_m) / length_m);
    return z;
  }
  /// Minimum image of a separation along the axis: dz - l nearbyint(dz / l), written
  /// without the division and the library call for |dz| < 1.5 l (positions are wrapped
  /// into the box, so differences are shorter than l): the same bits except for dz within
  /// an ulp of l/2, far beyond any contact.
  double min_image(double dz) const {
    if (!on) return dz;
    const double l = length_m, half = 0.5 * l;
    if (!(std::abs(dz) < 3.0 * half)) return dz - l * std::nearbyint(dz / l);
    return dz - l * static_cast<double>(static_cast<int>(dz > half) - static_cast<int>(dz < -half));
  }
  Vec3 min_image(Vec3 d) const {
    d.z() = min_image(d.z());
    return d;
  }
};

/// Cell index v taken around a periodic axis of n cells, into [0, n).
inline int wrap_cell(int v, int n) { return ((v % n) + n) % n; }

}  // namespace pdrig::sim::dem
