#pragma once
// The frozen bed: a mechanism control of the filling-rate study (docs/study.md, "Controls").
// Model: at an instant (the coupled run's first recorded interval) every particle of the DEM
// damper is glued where it lies, so the bed becomes one rigid body riding the damper gear's
// co-rotating frame: added mass and inertia, no contacts, no dissipation, no resonance of its
// own. A glued particle i at r_i (frame axes, from the gear axis origin) is at rest in the
// frame, so the walls must hold it against the frame's body acceleration
//     b_i = R(-theta) (g - a_o) + w^2 (r_x, r_y, 0) - w' z x r_i
// (gravity and the axis origin's inertial acceleration a_o turned into the frame, the
// centrifugal and the Euler terms; Coriolis is nil at rest), the same terms the DEM engine
// applies (sim/dem/integrator.cpp, add_body_forces); the particle's load on the walls is
// then m_i b_i, and its own spin, turning with the frame, needs the torque I_i w' about z
// (I_i = 2/5 m_i R_i^2, spheres). With the FE body (docs/flexible-body.md) the bed's load
// must reach the cavity wall at places: each particle's load goes to the wall triangle that
// the ray from the particle along its load at the freezing instant meets (the wall that
// carries it against the centrifugal field and gravity), applied at that hit point, so the
// triangles carry the bed where a real bed presses. The bed rides the gear's rigid motion (the
// gear centre's acceleration a_o and the gear's w), not the FE body's elastic motion.
// In the coupled loop (DemDamper::freeze_bed) the Euler terms are left out (w' = 0 here): the
// glued bed then adds its mass (weight, unbalance, d'Alembert force) but NOT its moment of
// inertia about the gear axis. Through the loop's explicit coupling (one interval's load held
// over the next) the reaction -J_bed w' feeds the gear's rotation, which with the FE body two
// way carries the body's torsional modes, back into w' and is unstable: at real stiffness, 85 %,
// the wall displacement grew to 0.1-0.3 mm within 0.06 s of freezing, with the term on the
// wall triangles or on the gear's rigid body alone; stable without it. The live bed's inertia
// acts through its contacts, which the loop carries stably. Adding J_bed (about 9 % of the
// driver's) to the gear model's inertia instead would be the implicit form. Units: SI.
#include <vector>

#include "sim/dem/engine.hpp"
#include "sim/dem/wall_load_book.hpp"

namespace pdrig::sim::coupling {

class FrozenBed {
 public:
  /// Glues the engine's particles where they are now, in its frame and walls.
  explicit FrozenBed(const dem::Engine& engine);

  /// The bed's load on the walls (frame axes, one slice: not scaled), with the frame at angle
  /// `theta` [rad], speed w [rad/s], angular acceleration w_dot [rad/s^2] and axis-origin
  /// acceleration a_o (inertial axes) [m/s^2]: totals (moment about the gear axis origin)
  /// and, with per_triangle, each wall triangle's force and moment about its centroid.
  void load(double theta, double w, double w_dot, const dem::Vec3& origin_acceleration_m_per_s2, bool per_triangle,
            dem::WallLoads& out) const;

  double mass_kg() const { return mass_; }
  /// Moment of inertia about the gear axis [kg m^2]: sum m_i (r_x^2 + r_y^2) + I_i.
  double axial_inertia_kg_m2() const { return axial_inertia_; }
  /// The triangle each particle's load goes to (-1: the walls have none).
  const std::vector<int>& carrier_triangle() const { return triangle_; }

 private:
  std::vector<dem::Vec3> r_;        // particle positions from the axis origin (frame axes)
  std::vector<double> m_;
  std::vector<int> triangle_;       // carrier triangle per particle
  std::vector<dem::Vec3> lever_;    // hit point - carrier triangle's centroid
  std::vector<dem::Vec3> centroid_; // per triangle
  dem::Vec3 gravity_ = dem::Vec3::Zero();
  double mass_ = 0, spin_inertia_ = 0, axial_inertia_ = 0;
};

}  // namespace pdrig::sim::coupling
