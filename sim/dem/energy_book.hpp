#pragma once
// Energy bookkeeping of the DEM [J], integration frame. Balance:
//   KE + elastic - (KE0 + elastic0) = wall_work + body_work - dissipated.
// The force pass adds each contact's stored and dissipated energy and the work of walls
// and body forces into the sums of its block of particles (BlockSums, written by the
// thread owning the block), and the update pass each particle's rolling dissipation and
// the friction book's lever-torque part with the full-step spin (integrator.cpp); after each force evaluation thread 0 adds the blocks in
// block order, so the totals have the same bits for any thread count.
#include <vector>

namespace pdrig::sim::dem {

/// Cumulative energy bookkeeping [J] in the integration frame (balance above).
struct Energies {
  double kinetic_translational_j = 0;
  double kinetic_rotational_j = 0;
  double elastic_j = 0;
  double dissipated_normal_j = 0;
  double dissipated_friction_j = 0;
  double dissipated_rolling_j = 0;
  double wall_work_j = 0;   // work done by moving walls on the particles
  double body_work_j = 0;   // gravity and fictitious forces
  double dissipated_total_j() const { return dissipated_normal_j + dissipated_friction_j + dissipated_rolling_j; }
  double mechanical_j() const { return kinetic_translational_j + kinetic_rotational_j + elastic_j; }
};

/// One block's sums of one force evaluation [J]; one cache line.
struct alignas(64) BlockSums {
  double e_el = 0, d_n = 0, d_f = 0, d_r = 0, w_wall = 0, w_body = 0;
};

class EnergyBook {
 public:
  /// The blocks' sums of a force evaluation, in block order: the elastic energy now and,
  /// when the evaluation ends a step (`step`), the step's dissipation and work.
  void add(const std::vector<BlockSums>& blocks, bool step) {
    double e_el = 0;
    BlockSums sum;
    for (const BlockSums& b : blocks) {
      e_el += b.e_el;
      sum.d_n += b.d_n; sum.d_f += b.d_f; sum.d_r += b.d_r; sum.w_wall += b.w_wall; sum.w_body += b.w_body;
    }
    elastic_now_j_ = e_el;
    if (!step) return;
    totals_.dissipated_normal_j += sum.d_n;
    totals_.dissipated_friction_j += sum.d_f;
    totals_.dissipated_rolling_j += sum.d_r;
    totals_.wall_work_j += sum.w_wall;
    totals_.body_work_j += sum.w_body;
  }
  /// Zero dissipation and work from now on.
  void reset_totals() { totals_ = Energies{}; }
  /// The totals with the kinetic energies given and the elastic energy now.
  Energies with(double kinetic_translational_j, double kinetic_rotational_j) const {
    Energies e = totals_;
    e.kinetic_translational_j = kinetic_translational_j;
    e.kinetic_rotational_j = kinetic_rotational_j;
    e.elastic_j = elastic_now_j_;
    return e;
  }

  void set_reference(double mechanical_j) { mech0_j_ = mechanical_j; has_reference_ = true; }
  void clear_reference() { has_reference_ = false; }
  bool has_reference() const { return has_reference_; }
  double reference_j() const { return mech0_j_; }  // KE0 + elastic0

 private:
  Energies totals_;
  double elastic_now_j_ = 0;  // stored at the last force evaluation
  double mech0_j_ = 0;
  bool has_reference_ = false;
};

}  // namespace pdrig::sim::dem
