#pragma once
// DEM engine for the particle damper (PHYSICS.md sections 3-4): spheres, triangle-mesh
// walls, velocity Verlet for translation and rotation, linked-cell Verlet lists with a
// skin, contact history that survives rebuilds and spatial re-sorting, OpenMP force loop.
//
// Frames: the particles are integrated either in the inertial frame, where the wall mesh
// turns about the gear axis (z through axis_origin) at speed_rad_per_s and translates
// with the prescribed vibration, or in the gear's co-rotating frame, where the mesh is
// still and the particles feel -w x (w x r) - 2 w x v - w' x r per unit mass plus the
// frame's vibration acceleration -R^T u''(t); gravity is turned into the frame.
//
// Data layout: structure of arrays (one contiguous array per particle quantity).
// Threading: step() runs the force loop on OpenMP threads; results are bitwise
// independent of the thread count: pair forces are computed once per pair (half list,
// owner = lower index) and the partner's share is gathered in a fixed order; energy sums
// run over fixed blocks of particles (kChunk) whose partial sums are added in order.
// Step structure: one parallel region for all steps up to the next list build; per step
// two passes: (1) pair forces; (2) gather of partner shares, wall and body forces, then at
// once the closing kick of this step, the opening kick and the drift of the next one and
// the list-displacement test (velocity Verlet, kick-drift-kick, with the two half kicks
// fused); then the step's sums on one thread. Each thread keeps its blocks of particles
// in both passes and from step to step, split to equal measured time (block_partition.hpp).
// The barriers between them spin briefly and then sleep, so a loaded machine (a thread
// preempted by another job) costs the waiting thread its time slice, not a spinning core.
// Pair kernel: the pair loop tests the distance of every listed pair and hands the
// touching ones to the contact law in batches (ContactLaw::evaluate_batch,
// contact/contact_batch.hpp); Hertz-Mindlin evaluates them in a vectorised kernel with
// the bits of its scalar law (tested). The kernel has a baseline
// x86-64 and an x86-64-v3 (AVX2) build picked at load time; the library builds with
// -ffp-contract=off, so both give the same bits: the kernel adds no dependence on the
// CPU (the C library's own per-CPU variants, e.g. of sin/cos for the mesh pose, may).
// Units: SI. Angular velocities are relative to the integration frame.
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "sim/dem/block_partition.hpp"
#include "sim/dem/contact/contact_law.hpp"
#include "sim/dem/material.hpp"
#include "sim/dem/vec3.hpp"
#include "sim/dem/wall_mesh.hpp"

namespace pdrig::sim::dem {

struct ParticleState {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_m_per_s = Vec3::Zero();
  Vec3 omega_rad_per_s = Vec3::Zero();
  double radius_m = 0;
  int material = 0;
};

enum class FrameKind { inertial, co_rotating };

/// Rigid motion of the gear carrying the cavity: rotation about the z axis through
/// axis_origin_m at constant speed, plus a sinusoidal translation (inertial direction)
/// u(t) = amplitude sin(2 pi f t) direction.
struct FrameMotion {
  FrameKind kind = FrameKind::inertial;
  double speed_rad_per_s = 0;
  Vec3 axis_origin_m = Vec3::Zero();
  double vibration_amplitude_m = 0;
  double vibration_frequency_hz = 0;
  Vec3 vibration_direction = Vec3::UnitY();
  /// Co-rotating frame driven by a coupled model (sim/coupling), replacing the sinusoid:
  /// frame angle angle_rad + speed (t - since_s), angular acceleration and inertial
  /// acceleration of the axis origin held as given until the next set_frame(); adds the
  /// Euler force -w' x r. The coupling updates them every interval.
  bool prescribed = false;
  double angle_rad = 0;
  double since_s = 0;
  double angular_acceleration_rad_per_s2 = 0;
  Vec3 origin_acceleration_m_per_s2 = Vec3::Zero();
};

struct EngineOptions {
  Vec3 gravity_m_per_s2 = Vec3::Zero();  // inertial
  double dt_s = 0;
  double skin_m = 0;
  int resort_interval = 20;  // re-sort particles by cell every N list builds (0: never)
  bool periodic_z = false;   // periodic along the cavity axis on [z_lo_m, z_hi_m)
  double z_lo_m = 0, z_hi_m = 0;
};

/// Cumulative energy bookkeeping [J] in the integration frame. Balance:
/// KE + elastic - (KE0 + elastic0) = wall_work + body_work - dissipated.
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

struct PairContact {
  int id_i, id_j;         // stable particle ids
  Vec3 point_m;
  Vec3 force_on_i_n;
};

struct WallContact {
  int id;                 // stable particle id
  int triangle;           // index into the mesh (element id: mesh.element_ids[triangle])
  Vec3 point_m;           // on the wall, integration frame
  Vec3 force_on_wall_n;
};

/// Loads of the current step on the walls, integration frame.
struct WallLoads {
  std::vector<Vec3> force_n;    // per triangle
  std::vector<Vec3> moment_nm;  // per triangle, about its centroid
  Vec3 total_force_n = Vec3::Zero();
  Vec3 total_moment_nm = Vec3::Zero();  // about the gear axis origin
};

struct EngineStats {
  long long list_builds = 0;
  long long resorts = 0;
  long long pair_contacts = 0;  // current step
  long long wall_contacts = 0;
  long long neighbour_pairs = 0;
};

class Engine {
 public:
  Engine(MaterialTable materials, std::unique_ptr<ContactLaw> law, EngineOptions options);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  /// Adds a particle; returns its stable id (0, 1, ... in order of addition).
  int add_particle(const ParticleState& p);
  void set_walls(WallMesh mesh, int material);
  void set_frame(const FrameMotion& motion);
  /// Replaces the frame motion between steps without invalidating neighbour lists or
  /// forces (the coupling's per-interval update: the new body forces apply from the
  /// next force evaluation, a lag of one step).
  void update_frame(const FrameMotion& motion);

  /// Advances n steps of dt.
  void step(long long n = 1);
  double time_s() const { return time_s_; }
  double dt_s() const { return opt_.dt_s; }

  std::size_t size() const { return pos_.size(); }
  /// Particle i in current storage order (changes at re-sorts); id(i) is stable.
  int id(std::size_t i) const { return id_[i]; }
  const Vec3& position(std::size_t i) const { return pos_[i]; }
  const Vec3& velocity(std::size_t i) const { return vel_[i]; }
  const Vec3& omega(std::size_t i) const { return omega_[i]; }
  double radius(std::size_t i) const { return radius_[i]; }
  /// Storage index of a stable id.
  std::size_t index_of(int id) const;
  /// Overwrites the velocity of particle i (storage order), e.g. for initial conditions.
  void set_velocity(std::size_t i, const Vec3& v) { vel_[i] = v; energies_valid_ = false; }
  void set_omega(std::size_t i, const Vec3& w) { omega_[i] = w; energies_valid_ = false; }

  Energies energies();
  /// (KE + elastic) - (KE0 + elastic0) - wall_work - body_work + dissipated.
  double energy_balance_residual_j();

  const WallMesh& walls() const { return mesh_; }
  /// Wall mesh vertices at the current time, integration frame.
  std::vector<Vec3> wall_vertices_now() const;
  const WallLoads& wall_loads() const { return loads_; }
  /// Running sums of the per-step wall loads (the loads of every force evaluation that
  /// ends a step) since reset_wall_load_sums(), for interval means without stepping one
  /// step per call: `per_triangle` false sums the totals only. Off by default (costs one
  /// pass over the particles' wall slots per step). Each step's loads are formed as in
  /// wall_loads() and added in step order.
  void keep_wall_load_sums(bool on, bool per_triangle);
  void reset_wall_load_sums();
  const WallLoads& wall_load_sums() const { return load_sums_; }
  long long wall_load_sum_steps() const { return load_sum_steps_; }
  std::vector<PairContact> pair_contacts() const;
  std::vector<WallContact> wall_contacts() const;
  const EngineStats& stats() const { return stats_; }
  const MaterialTable& materials() const { return materials_; }
  const ContactLaw& law() const { return *law_; }
  const FrameMotion& frame() const { return frame_; }
  const EngineOptions& options() const { return opt_; }

  /// Smallest Rayleigh time over the particle materials and radii present [s].
  double rayleigh_time_s() const;

 private:
  struct WallSlot {
    int triangle = -1;
    ContactHistory history;
    Vec3 point_m = Vec3::Zero();
    Vec3 force_n = Vec3::Zero();   // on the particle
    Vec3 rolling_torque_nm = Vec3::Zero();  // on the particle
  };
  static constexpr int kWallSlots = 6;

  struct alignas(64) ChunkSums {  // per block of kChunk particles, this force evaluation [J]; one cache line
    double e_el = 0, d_n = 0, d_f = 0, d_r = 0, w_wall = 0, w_body = 0;
  };
  static constexpr std::ptrdiff_t kChunk = 256;
  // What force_pass() does to each particle once its force is complete.
  enum class After { none, kick_drift, half_kick };
  struct MeshPose { double cos = 1, sin = 0; Vec3 u = Vec3::Zero(); };

  void compute_forces();
  /// Up to `nsteps` force evaluations in one parallel region, each followed per particle
  /// by kick and drift (the last one by `last_after`), with the step's bookkeeping
  /// (end_of_step). Stops early after a step whose drifted positions need a list build
  /// (tested against the mesh pose at the new time; `rebuild` set). Returns the steps run.
  /// With open_first, the first step's opening half kick and drift run first; if they make
  /// a list build due (or the lists are invalid), it returns 0 with `rebuild` set.
  long long force_pass(After last_after, long long nsteps, bool& rebuild, bool open_first = false);
  /// Energy sums, wall-load sums and time advance after a force evaluation (thread 0).
  void end_of_step(After after);
  MeshPose mesh_pose_at(double t) const;
  void build_lists();
  void resort();
  void build_triangle_grid();
  void update_mesh_transform();
  void wall_forces(std::size_t i, ChunkSums& sums);
  Vec3 to_body(const Vec3& x) const;
  Vec3 from_body(const Vec3& x) const;
  Vec3 min_image(Vec3 d) const;
  // One wall contact's load on its triangle: force, moment about the triangle's centroid
  // and about the axis origin (for the resultant).
  struct WallLoadEntry { int triangle; Vec3 force_n, moment_centroid_nm, moment_origin_nm; };
  WallLoadEntry wall_load_entry(const WallSlot& ws) const;
  void clear_wall_loads();
  void add_wall_load(const WallLoadEntry& e);
  void accumulate_wall_loads();
  void add_to_wall_load_sums();
  void initialise_energy();

  MaterialTable materials_;
  std::unique_ptr<ContactLaw> law_;
  EngineOptions opt_;
  FrameMotion frame_;
  double time_s_ = 0;

  // Particles (structure of arrays).
  std::vector<Vec3> pos_, vel_, omega_, force_, torque_;
  std::vector<Vec3> body_build_;  // body-frame positions at the last list build
  std::vector<double> radius_, inv_mass_, inv_inertia_, mass_;
  std::vector<int> material_, id_;
  std::vector<std::array<WallSlot, kWallSlots>> wall_slots_;
  std::vector<unsigned char> wall_count_;
  std::vector<ChunkSums> chunk_;
  BlockPartition blocks_;  // force_pass's blocks per thread (both passes)
  double elastic_now_j_ = 0;  // stored elastic energy at the last force evaluation
  double max_radius_ = 0;

  // Half neighbour list (CSR by owner i < j) with per-pair history and partner results.
  std::vector<int> nbr_offset_, nbr_j_;
  std::vector<ContactHistory> pair_hist_;
  // The partner's share of each pair, stored in partner order (slot q of partner_pair_) so
  // the gather reads each particle's shares contiguously; zero for pairs not in contact.
  struct PairShare { Vec3 force_n, torque_nm; };  // on the partner j
  std::vector<PairShare> pair_share_;
  std::vector<int> pair_slot_;  // pair -> its slot in partner order
  std::vector<unsigned char> pair_active_;  // in contact at the last force pass
  std::vector<int> partner_offset_, partner_pair_;  // pairs in which a particle is j
  long long builds_since_resort_ = 0;

  // Walls.
  WallMesh mesh_;
  int wall_material_ = -1;
  std::vector<Vec3> tri_centroid_;
  std::vector<Vec3> tri_normal_;      // unit, body frame
  std::vector<double> tri_offset_m_;  // normal . vertex 0: plane distance = n . x - offset
  Vec3 grid_lo_ = Vec3::Zero();
  double grid_cell_ = 0;
  std::array<int, 3> grid_n_{0, 0, 0};
  std::vector<int> grid_offset_, grid_tri_;
  std::vector<int> cand_offset_, cand_tri_;  // per particle wall candidates
  // Mesh pose in the integration frame: x = o + R (X - o) + u.
  double mesh_angle_ = 0, mesh_omega_ = 0, mesh_cos_ = 1, mesh_sin_ = 0;
  Vec3 mesh_u_ = Vec3::Zero(), mesh_u_dot_ = Vec3::Zero();
  // Co-rotating frame quantities.
  Vec3 frame_body_accel_ = Vec3::Zero();  // gravity and vibration in the frame, per unit mass

  WallLoads loads_;
  WallLoads load_sums_;
  bool keep_sums_ = false, sums_per_triangle_ = false;
  long long load_sum_steps_ = 0;
  std::vector<int> touched_tri_;  // triangles with wall contacts at the last accumulation
  std::vector<unsigned char> tri_touched_;
  std::vector<std::vector<WallLoadEntry>> block_wall_;  // per block: this step's wall contacts
  EngineStats stats_;
  bool forces_valid_ = false;
  bool lists_valid_ = false;
  bool energies_valid_ = false;
  Energies acc_;  // cumulative terms
  double mech0_ = 0;
  bool have_mech0_ = false;
};

}  // namespace pdrig::sim::dem
