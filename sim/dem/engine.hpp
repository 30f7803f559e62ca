#pragma once
// DEM engine for the particle damper (docs/model.md sections 3-4): spheres, triangle-mesh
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
// owner = lower index) and added to the partner's sum in one fixed order, owners decreasing
// (integrator.cpp, top: straight into the sum, or through a share where the partner lies in
// another thread's range); energy sums run over fixed blocks of particles whose partial
// sums are added in order.
// Step structure: one parallel region for all steps up to the next list build; per step
// two passes: (1) pair forces; (2) partner sums, wall and body forces, then at
// once the closing kick of this step, the opening kick and the drift of the next one and
// the list-displacement test (velocity Verlet, kick-drift-kick, with the two half kicks
// fused); then the step's sums on one thread. Each thread keeps its blocks of particles
// in both passes and from step to step, split to equal measured time (block_partition.hpp).
// The barriers between them spin briefly and then sleep, so a loaded machine (a thread
// preempted by another job) costs the waiting thread its time slice, not a spinning core.
// Pair kernel: the pair loop tests the distance of every listed pair and hands the
// touching ones to the contact law in batches (ContactLaw::evaluate_batch,
// contact/contact_batch.hpp); Hertz-Mindlin evaluates them in a vectorised kernel with the
// bits of its scalar law (tested), explicit SIMD for AVX-512F or AVX2 or a plain C++
// reference loop, picked at run time for the CPU (contact/hertz_mindlin.hpp, HmTarget); the
// library builds with -ffp-contract=off, so all give the same bits: the kernel adds no
// dependence on the CPU (the C library's own per-CPU variants, e.g. of sin/cos for the mesh
// pose, may). Wall contacts call the law's evaluate().
// Where it is: engine.cpp (set-up, the step driver, results), neighbour_search.cpp (list
// builds and re-sorts; cell_grid, triangle_grid, pair_list), integrator.cpp (the force
// pass: pair forces, gather, body forces, kicks and drifts), wall_contacts.cpp,
// energy_book.hpp and wall_load_book.hpp (the step's sums), thread_team.hpp (barrier).
// Units: SI. Angular velocities are relative to the integration frame.
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "sim/dem/block_partition.hpp"
#include "sim/dem/contact/contact_law.hpp"
#include "sim/dem/energy_book.hpp"
#include "sim/dem/material.hpp"
#include "sim/dem/pair_list.hpp"
#include "sim/dem/periodic_axis.hpp"
#include "sim/dem/sphere_triangle.hpp"
#include "sim/dem/triangle_grid.hpp"
#include "sim/dem/vec3.hpp"
#include "sim/dem/wall_load_book.hpp"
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

  /// Evaluates the forces of the current state if add_particle, set_walls or set_frame
  /// changed it since (lists, forces, wall loads, and the reference energy of the
  /// balance on the first call). step() does it itself; the observers below that report
  /// forces or energies need it after such a change. Throws naming a material pair
  /// without coefficients.
  void prepare();
  /// Advances n steps of dt.
  void step(long long n = 1);
  double time_s() const { return time_s_; }
  double dt_s() const { return opt_.dt_s; }
  /// A new step for the following step() calls. Between two calls the state is one
  /// instant's (positions, velocities and the forces of that state: the last step ends
  /// with its closing half kick), so velocity Verlet restarts there with any step; the
  /// contact histories are displacements, not counts of steps. Used to run one settled
  /// state on at several steps (`pdrig bed-response --record-step-divisor`).
  void set_time_step(double dt_s);

  std::size_t size() const { return pos_.size(); }
  /// Particle i in current storage order (changes at re-sorts); id(i) is stable.
  int id(std::size_t i) const { return id_[i]; }
  const Vec3& position(std::size_t i) const { return pos_[i]; }
  const Vec3& velocity(std::size_t i) const { return vel_[i]; }
  const Vec3& omega(std::size_t i) const { return omega_[i]; }
  double radius(std::size_t i) const { return radius_[i]; }
  /// Force on particle i at the last force evaluation (pairs, walls, body forces) [N].
  const Vec3& force(std::size_t i) const { return force_[i]; }
  double mass_kg(std::size_t i) const { return mass_[i]; }
  /// Storage index of a stable id.
  std::size_t index_of(int id) const;

  /// Energies of the current state (kinetic now, elastic at the last force evaluation,
  /// the cumulative terms since prepare()). Needs prepare() or step() after a change
  /// (throws std::logic_error otherwise).
  Energies energies() const;
  /// (KE + elastic) - (KE0 + elastic0) - wall_work - body_work + dissipated. As energies().
  double energy_balance_residual_j() const;

  /// Walls that deform (FlexibleGear, elastic_walls = "full"): from now on mesh vertex k
  /// sits at its rest position (as given to set_walls) + u_k + v_k (t - now) and moves at v_k,
  /// body frame, on top of the frame's motion, until the next call (the coupling calls it
  /// per interval: u the displacement at the interval's start, v = (u_end - u) / interval).
  /// Contacts see the wall velocity interpolated linearly from the vertices (its work is in
  /// wall_work_j). Throws std::invalid_argument for sizes other than the vertex count or a
  /// displacement beyond a quarter of the skin (the lists assume walls that move less).
  void set_wall_deformation(std::vector<Vec3> displacement_m, std::vector<Vec3> velocity_m_per_s);
  bool walls_deform() const { return !wall_v_.empty(); }
  const WallMesh& walls() const { return mesh_; }
  /// Wall mesh vertices at the current time, integration frame.
  std::vector<Vec3> wall_vertices_now() const;
  const WallLoads& wall_loads() const { return wall_book_.loads(); }
  /// Running sums of the per-step wall loads (the loads of every force evaluation that
  /// ends a step) since the last keep_wall_load_sums() (which resets them), for interval
  /// means without stepping one step per call: `per_triangle` false sums the totals only.
  /// Off by default (costs one pass over the particles' wall slots per step). Each step's
  /// loads are formed as in wall_loads() and added in step order.
  void keep_wall_load_sums(bool on, bool per_triangle) { wall_book_.keep_sums(on, per_triangle); }
  const WallLoads& wall_load_sums() const { return wall_book_.sums(); }
  /// Keeps every touching pair's force on its partner after each force evaluation (off by
  /// default: it costs the step a quarter of its time on a large bed), for pair_contacts().
  /// Takes effect from the next force evaluation; results do not depend on it.
  void keep_pair_forces(bool on) { keep_pair_forces_ = on; }
  /// The touching pairs with their forces at the last force evaluation; needs that
  /// evaluation to have run with keep_pair_forces(true) (throws std::logic_error otherwise).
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
  static constexpr std::ptrdiff_t kBlock = 256;  // particles per block (threads, sums)
  // What force_pass() does to each particle once its force is complete.
  enum class After { none, kick_drift, half_kick };
  // Mesh pose in the integration frame: x = o + R(angle) (X - o) + u.
  struct MeshPose { double cos = 1, sin = 0; Vec3 u = Vec3::Zero(); };
  struct PassContext;  // integrator.cpp
  struct StepPlan;

  // engine.cpp: the frame and the mesh pose.
  void update_mesh_transform();
  void deform_walls();  // vertices, planes and centroids at time_s_ (set_wall_deformation)
  Vec3 wall_velocity_body(int tri, const Vec3& q_body) const;  // wall_contacts.cpp
  MeshPose mesh_pose_at(double t) const;
  Vec3 to_body(const MeshPose& p, const Vec3& x) const {
    const Vec3& o = frame_.axis_origin_m;
    return o + rot_z(p.cos, -p.sin, x - o - p.u);
  }
  Vec3 to_body(const Vec3& x) const { return to_body(pose_, x); }
  Vec3 from_body(const Vec3& x) const {
    const Vec3& o = frame_.axis_origin_m;
    return o + rot_z(pose_.cos, pose_.sin, x - o) + pose_.u;
  }
  static Vec3 rot_z(double c, double s, const Vec3& v) { return Vec3(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()); }
  void check_material_pairs() const;
  void require_forces(const char* what) const;

  // neighbour_search.cpp: list builds and re-sorts.
  void build_lists();
  std::vector<PairList::Part> find_pairs(const PairList& old) const;
  void find_wall_candidates();
  void resort();

  // wall_contacts.cpp.
  // The closest point of a triangle is no nearer than its plane: one dot product rejects
  // most triangles; the margin covers the round-off of the plane distance, so no contact
  // the exact test would find is skipped.
  bool beyond_plane(int tri, const Vec3& x_body, double reach_m) const {
    return std::abs(tri_normal_[tri].dot(x_body) - tri_offset_m_[tri]) > reach_m * (1.0 + 1e-9);
  }
  ClosestPoint closest_on(int tri, const Vec3& x_body) const {
    const auto& tv = mesh_.triangles[tri];
    return closest_point_on_triangle(x_body, mesh_.vertices_m[tv[0]], mesh_.vertices_m[tv[1]], mesh_.vertices_m[tv[2]]);
  }
  struct WallHit { int tri; TriangleRegion region; Vec3 q; double dist; };
  static constexpr int kMaxWallHits = 32;
  int find_wall_hits(std::size_t i, const Vec3& x_body, WallHit (&hits)[kMaxWallHits]) const;
  int drop_repeated_hits(const WallHit* hits, int nh, const Vec3& x_body, double radius_m, int (&accepted)[kWallSlots]) const;
  bool bends_towards(int tri, int other, const Vec3& x_body, double radius_m) const;
  void wall_forces(std::size_t i, BlockSums& sums);
  WallLoadEntry wall_load_entry(const WallSlot& ws) const;
  void accumulate_wall_loads();

  // integrator.cpp: the force pass and its steps.
  void compute_forces();
  /// Up to `nsteps` force evaluations in one parallel region, each followed per particle
  /// by kick and drift (the last one by `last_after`), with the step's bookkeeping
  /// (end_of_step). Stops early after a step whose drifted positions need a list build
  /// (tested against the mesh pose at the new time; `rebuild` set). Returns the steps run.
  /// With open_first, the first step's opening half kick and drift run first; if they make
  /// a list build due (or the lists are invalid), it returns 0 with `rebuild` set.
  long long force_pass(After last_after, long long nsteps, bool& rebuild, bool open_first = false);
  bool open_step(PassContext& ctx, int tid, int team);
  void run_steps(PassContext& ctx, ContactBatch& batch, int tid, int team);
  StepPlan plan_step(const PassContext& ctx, long long step) const;
  BlockSums pair_forces(const PassContext& ctx, ContactBatch& batch, std::ptrdiff_t block, std::ptrdiff_t mine_end,
                        long long& contacts);
  void flush_batch(const PassContext& ctx, ContactBatch& batch, int nb, std::ptrdiff_t mine_end, BlockSums& sums,
                   long long& contacts);
  void count_cross_shares(const PassContext& ctx, int team);
  void update_block(const PassContext& ctx, const StepPlan& plan, std::ptrdiff_t block, int& rebuild_flag);
  void add_body_forces(const PassContext& ctx, std::ptrdiff_t i, BlockSums& sums);
  void drift(Vec3& x, const Vec3& v) const {
    x += opt_.dt_s * v;
    x.z() = z_.wrap_position(x.z());
  }
  /// Moved more than half the skin relative to the cavity since the build (see build_lists).
  bool moved_beyond_skin(std::size_t i, const MeshPose& pose) const {
    const Vec3 d = to_body(pose, pos_[i]) - body_build_[i];
    // A particle that has wrapped round the periodic axis since the build holds the wall
    // candidates of its old image, at the slice's other end: without a build it loses its
    // wall, sinks into it under the field and meets it deep at the next build (the 35 W
    // burst, docs/dem-config.md "The time step at real stiffness"). Positions are wrapped
    // into the box, so a raw axial displacement beyond half the slice is a wrap.
    if (z_.on && std::abs(d.z()) > 0.5 * z_.length_m) return true;
    return z_.min_image(d).squaredNorm() > 0.25 * opt_.skin_m * opt_.skin_m;
  }
  /// Energy sums, wall-load sums and time advance after a force evaluation (thread 0).
  void end_of_step(After after);

  MaterialTable materials_;
  std::unique_ptr<ContactLaw> law_;
  EngineOptions opt_;
  PeriodicAxis z_;
  FrameMotion frame_;
  double time_s_ = 0;

  // Particles (structure of arrays).
  std::vector<Vec3> pos_, vel_, omega_, force_, torque_;
  // The rolling torques each particle receives in the step (pairs and walls; part of
  // torque_), for the rolling book; used only with rolling_ (some pair has mu_r > 0).
  std::vector<Vec3> rolling_torque_;
  bool rolling_ = false;
  std::vector<Vec3> body_build_;  // body-frame positions at the last list build
  std::vector<double> radius_, inv_mass_, inv_inertia_, mass_;
  std::vector<int> material_, id_;
  double max_radius_ = 0;

  // Contacts: particle pairs and each particle's wall contacts and candidates.
  PairList pairs_;
  long long builds_since_resort_ = 0;
  std::vector<std::array<WallSlot, kWallSlots>> wall_slots_;
  std::vector<unsigned char> wall_count_;
  std::vector<int> cand_offset_, cand_tri_;  // per particle wall candidates (CSR)

  // Walls (body frame) and their pose.
  WallMesh mesh_;
  int wall_material_ = -1;
  std::vector<Vec3> tri_centroid_;
  std::vector<Vec3> tri_normal_;      // unit
  std::vector<double> tri_offset_m_;  // normal . vertex 0: plane distance = n . x - offset
  TriangleGrid tri_grid_;
  // Deforming walls (set_wall_deformation; empty: rigid): rest vertices, displacement at
  // wall_t0_s_ and velocity per vertex, body frame.
  std::vector<Vec3> rest_vertices_m_, wall_u0_m_, wall_v_;
  double wall_t0_s_ = 0;
  MeshPose pose_;                     // at time_s_
  double mesh_omega_ = 0;
  Vec3 mesh_u_dot_ = Vec3::Zero();
  Vec3 frame_body_accel_ = Vec3::Zero();  // gravity and vibration in the frame, per unit mass

  // The force pass's threads and the step's books.
  BlockPartition blocks_;  // force_pass's blocks per thread (both passes)
  std::vector<BlockSums> block_sums_;
  // The partners' sums of the pair pass (integrator.cpp, top): zero between passes.
  std::vector<Vec3> partner_force_, partner_torque_, partner_rolling_;
  // Per particle, its first partner slots that are shares (owners in an earlier thread's
  // range), for the thread ends cross_ends_ and list build cross_build_.
  std::vector<int> cross_count_;
  std::vector<std::ptrdiff_t> cross_ends_;
  long long cross_build_ = -1;
  bool keep_pair_forces_ = false;  // every pair's share kept (pair_contacts)
  bool pair_forces_kept_ = false;  // the last force pass kept them
  EnergyBook energy_;
  WallLoadBook wall_book_;
  EngineStats stats_;
  bool forces_valid_ = false;
  bool lists_valid_ = false;
};

}  // namespace pdrig::sim::dem
