#pragma once
// Lumped spur gear pair after Kahraman & Singh (J. Sound Vib. 142(1), 1990) with the
// lateral degrees of freedom of both gear centres (PHYSICS.md section 2). SI units.
// DOFs q = [x1, y1, th1, x2, y2, th2]: y along the line of action, x across it, th the
// torsional deviation from the nominal rotation (each gear in its own sense of
// rotation). Dynamic transmission error along the line of action
//   delta = r_b1 th1 - r_b2 th2 + y1 - y2 - e(t),
// mesh force W = k(t) f(delta) + c_m d(delta)/dt, f = backlash dead zone (half-width b),
// sliding friction across the line of action mu W sgn(pitch-point side), with the
// side switching at the pitch point once per mesh cycle (phase s_p).
//   m1 x1'' + c_b x1' + k_b x1 = -mu s W        m2 x2'' + c_b x2' + k_b x2 = +mu s W
//   m1 y1'' + c_b y1' + k_b y1 = -W + F_p,y     m2 y2'' + c_b y2' + k_b y2 = +W
//   I1 th1'' = T_1 - r_b1 W + T_p                I2 th2'' = r_b2 W - T_L
// T_L the load torque on the driven gear, T_1 = r_b1 T_L / r_b2 - k_mot th1 - c_mot th1'
// the motor holding the input speed (a torsional spring-damper to the ideal speed
// source; k_mot = c_mot = 0 gives a free driver). F_p is an external force on gear 1's
// centre (the particle damper's resultant when gear 1 carries the damper; the coupling
// supplies it, with its torque T_p). The undamped torsional mesh mode of the free pair with rigid bearings
// has omega^2 = k (r_b1^2 / I1 + r_b2^2 / I2) = k / m_eq.

#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "sim/gear/gear_geometry.hpp"
#include "sim/gear/mesh_stiffness.hpp"

namespace pdrig::sim::gear {

struct GearBody {
  double mass_kg = 0;
  double inertia_kg_m2 = 0;
  double bearing_stiffness_n_per_m = 0;   ///< per lateral direction; 0 with rigid = true
  double bearing_damping_n_s_per_m = 0;
  bool rigid_bearings = false;            ///< lateral DOFs held at zero
};

struct GearPairParams {
  GearPairGeometry geometry;
  MeshStiffness stiffness;
  double mesh_damping_n_s_per_m = 0;
  double backlash_half_m = 0;             ///< b; 0 = no backlash
  std::vector<TransmissionErrorHarmonic> transmission_error;
  double friction_coefficient = 0;        ///< mu between the flanks
  double pitch_point_phase = 0.5;         ///< s_p: fraction of the mesh cycle before the pitch point
  GearBody driver, driven;
  double driver_speed_rpm = 0;
  double load_torque_n_m = 0;             ///< T_L on the driven gear
  double motor_stiffness_n_m_per_rad = 0;
  double motor_damping_n_m_s_per_rad = 0;
};

enum Dof { x1 = 0, y1, th1, x2, y2, th2, dof_count };

class GearPairModel {
 public:
  explicit GearPairModel(GearPairParams p);

  const GearPairParams& params() const { return p_; }
  double mesh_frequency_hz() const { return p_.geometry.mesh_frequency_hz(p_.driver_speed_rpm); }
  /// Equivalent mass of the torsional mesh mode, I1 I2 / (I1 r_b2^2 + I2 r_b1^2) [kg].
  double equivalent_mass_kg() const;

  /// State z = [q; q'] (12 values). External load on gear 1 (the damper's resultant):
  /// force on its centre (x, y) [N] and torque about its axis in its sense of rotation [N m].
  void rhs(double t, const Eigen::VectorXd& z, Eigen::VectorXd& dz,
           const Eigen::Vector2d& external_force_n = Eigen::Vector2d::Zero(),
           double external_torque_n_m = 0) const;

  double dynamic_transmission_error_m(double t, const Eigen::VectorXd& z) const;
  double mesh_force_n(double t, const Eigen::VectorXd& z) const;
  /// Times in (t0, t1) where k(t) jumps (contact changes), ascending.
  std::vector<double> stiffness_jumps(double t0, double t1) const;
  /// Static state under the load torque with the mean stiffness (good initial condition).
  Eigen::VectorXd static_state() const;

 private:
  GearPairParams p_;
  double rb1_, rb2_;
};

}  // namespace pdrig::sim::gear
