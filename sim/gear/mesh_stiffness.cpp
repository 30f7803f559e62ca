#include "sim/gear/mesh_stiffness.hpp"

#include <cmath>
#include <stdexcept>

#include "config/value_text.hpp"

namespace pdrig::sim::gear {

MeshStiffness MeshStiffness::rectangular(double mean, double eps, double ratio) {
  if (!(mean > 0)) throw std::invalid_argument("mean mesh stiffness " + config::value_text(mean) + " N/m: must be > 0");
  if (!(eps >= 1 && eps < 2)) throw std::invalid_argument("rectangular mesh stiffness: contact ratio " + config::value_text(eps) + ": needs 1 <= ratio < 2");
  if (!(ratio >= 1)) throw std::invalid_argument("double/single contact stiffness ratio " + config::value_text(ratio) + ": must be >= 1");
  MeshStiffness m;
  m.single_ = mean / ((2 - eps) + ratio * (eps - 1));
  m.double_ = ratio * m.single_;
  m.mean_ = mean;
  m.switch_ = eps - 1;
  return m;
}

MeshStiffness MeshStiffness::iso6336(const GearPairGeometry& g) {
  const double z1 = g.driver_teeth, z2 = g.driven_teeth;
  const double x1 = g.driver_profile_shift, x2 = g.driven_profile_shift;
  const double q = 0.04723 + 0.15551 / z1 + 0.25791 / z2 - 0.00635 * x1 - 0.11654 * x1 / z1 -
                   0.00193 * x2 - 0.24188 * x2 / z2 + 0.00529 * x1 * x1 + 0.00182 * x2 * x2;
  const double c_th = 1.0 / q;                       // N/(mm um)
  const double c_single = 0.8 * c_th * 1e9;          // N/m per m of face width
  const double eps = g.contact_ratio();
  if (eps >= 2) throw std::invalid_argument("iso6336 mesh stiffness: contact ratio " + config::value_text(eps) + ": supported below 2 only");
  const double k_single = c_single * g.face_width_m;
  const double k_mean = c_single * (0.75 * eps + 0.25) * g.face_width_m;
  MeshStiffness m = rectangular(k_mean, eps, 1.75);
  m.single_ = k_single;  // identical to the value rectangular() derives; kept exact
  return m;
}

MeshStiffness MeshStiffness::constant(double k) {
  if (!(k > 0)) throw std::invalid_argument("mesh stiffness " + config::value_text(k) + " N/m: must be > 0");
  MeshStiffness m;
  m.mean_ = m.single_ = m.double_ = k;
  m.switch_ = 0;
  return m;
}

double MeshStiffness::at_phase(double phase) const { return phase < switch_ ? double_ : single_; }

double transmission_error_m(const std::vector<TransmissionErrorHarmonic>& h, double mesh_hz, double t) {
  double e = 0;
  for (const auto& k : h) e += k.amplitude_m * std::sin(2 * M_PI * k.order * mesh_hz * t + k.phase_rad);
  return e;
}

double transmission_error_rate_m_per_s(const std::vector<TransmissionErrorHarmonic>& h, double mesh_hz,
                                       double t) {
  double e = 0;
  for (const auto& k : h) {
    const double w = 2 * M_PI * k.order * mesh_hz;
    e += k.amplitude_m * w * std::cos(w * t + k.phase_rad);
  }
  return e;
}

}  // namespace pdrig::sim::gear
