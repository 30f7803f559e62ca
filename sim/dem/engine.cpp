// DEM engine implementation; model and sources in engine.hpp and contact/*.cpp.
#include "sim/dem/engine.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sim/dem/contact/kernels.hpp"
#include "sim/dem/sphere_triangle.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace pdrig::sim::dem {

namespace {
inline Vec3 rot_z(double c, double s, const Vec3& v) {
  return Vec3(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
}
// Minimum image along a periodic axis of length l: dz - l nearbyint(dz / l), written
// without the division and the library call for |dz| < 1.5 l (positions are wrapped
// into the box, so differences are shorter than l): the same bits except for dz within
// an ulp of l/2, far beyond any contact.
inline double wrap_z(double dz, double l) {
  const double half = 0.5 * l;
  if (!(std::abs(dz) < 3.0 * half)) return dz - l * std::nearbyint(dz / l);
  return dz - l * static_cast<double>(static_cast<int>(dz > half) - static_cast<int>(dz < -half));
}
// Barrier of the step loop's threads: spins briefly (a barrier on a quiet machine ends
// within microseconds), then sleeps on the futex, so that on a loaded machine a waiting
// thread gives its core to the one it waits for instead of spinning for milliseconds
// (libgomp's own barriers spin about 300k rounds before sleeping).
class TeamBarrier {
 public:
  void wait(int team) {
    if (team <= 1) return;
    const unsigned gen = gen_.load(std::memory_order_acquire);
    if (count_.fetch_add(1, std::memory_order_acq_rel) + 1 == team) {
      count_.store(0, std::memory_order_relaxed);
      gen_.store(gen + 1, std::memory_order_release);
      gen_.notify_all();
      return;
    }
    for (int k = 0; k < kSpin; ++k) {
      if (gen_.load(std::memory_order_acquire) != gen) return;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    while (gen_.load(std::memory_order_acquire) == gen) gen_.wait(gen, std::memory_order_acquire);
  }

 private:
  static constexpr int kSpin = 2000;  // tens of microseconds
  alignas(64) std::atomic<int> count_{0};
  alignas(64) std::atomic<unsigned> gen_{0};
};
// floor(v) as an int without the library call (baseline x86-64 has no rounding
// instruction): exact for |v| < 1e9, the library beyond.
inline int floor_int(double v) {
  if (!(std::abs(v) < 1e9)) return static_cast<int>(std::floor(v));
  const int t = static_cast<int>(v);
  return t - static_cast<int>(v < static_cast<double>(t));
}
int thread_count() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}
// Below this many particles the fork/join cost of a parallel region exceeds the work
// (and on a loaded machine idle threads wait long), so small systems run serially.
constexpr std::ptrdiff_t kParallelMin = 1024;
int thread_id() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
}  // namespace

Engine::Engine(MaterialTable materials, std::unique_ptr<ContactLaw> law, EngineOptions options)
    : materials_(std::move(materials)), law_(std::move(law)), opt_(options) {
  if (!law_) throw std::invalid_argument("dem engine: no contact law");
  if (!(opt_.dt_s > 0)) throw std::invalid_argument("dem engine: dt_s must be > 0");
  if (!(opt_.skin_m >= 0)) throw std::invalid_argument("dem engine: skin_m must be >= 0");
  if (opt_.periodic_z && !(opt_.z_hi_m > opt_.z_lo_m))
    throw std::invalid_argument("dem engine: periodic_z needs z_hi_m > z_lo_m");
}

Engine::~Engine() = default;

int Engine::add_particle(const ParticleState& p) {
  if (!(p.radius_m > 0)) throw std::invalid_argument("dem particle: radius_m must be > 0");
  if (p.material < 0 || p.material >= materials_.size())
    throw std::invalid_argument("dem particle: material index out of range");
  const Material& m = materials_.material(p.material);
  const double mass = m.density_kg_per_m3 * 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius_m, 3);
  pos_.push_back(p.position_m);
  vel_.push_back(p.velocity_m_per_s);
  omega_.push_back(p.omega_rad_per_s);
  force_.push_back(Vec3::Zero());
  torque_.push_back(Vec3::Zero());
  body_build_.push_back(p.position_m);
  radius_.push_back(p.radius_m);
  mass_.push_back(mass);
  inv_mass_.push_back(1.0 / mass);
  inv_inertia_.push_back(1.0 / (0.4 * mass * p.radius_m * p.radius_m));
  material_.push_back(p.material);
  const int id = static_cast<int>(id_.size());
  id_.push_back(id);
  wall_slots_.emplace_back();
  wall_count_.push_back(0);
  max_radius_ = std::max(max_radius_, p.radius_m);
  lists_valid_ = forces_valid_ = energies_valid_ = false;
  have_mech0_ = false;
  return id;
}

std::size_t Engine::index_of(int id) const {
  for (std::size_t i = 0; i < id_.size(); ++i)
    if (id_[i] == id) return i;
  throw std::out_of_range("dem engine: no particle with id " + std::to_string(id));
}

void Engine::set_walls(WallMesh mesh, int material) {
  mesh.validate("dem walls");
  if (material < 0 || material >= materials_.size()) throw std::invalid_argument("dem walls: bad material");
  mesh_ = std::move(mesh);
  wall_material_ = material;
  tri_centroid_.clear();
  for (const auto& t : mesh_.triangles)
    tri_centroid_.push_back((mesh_.vertices_m[t[0]] + mesh_.vertices_m[t[1]] + mesh_.vertices_m[t[2]]) / 3.0);
  tri_normal_.clear();
  tri_offset_m_.clear();
  for (const auto& t : mesh_.triangles) {
    const Vec3& a = mesh_.vertices_m[t[0]];
    const Vec3 nrm = (mesh_.vertices_m[t[1]] - a).cross(mesh_.vertices_m[t[2]] - a).normalized();
    tri_normal_.push_back(nrm);
    tri_offset_m_.push_back(nrm.dot(a));
  }
  loads_.force_n.assign(mesh_.size(), Vec3::Zero());
  loads_.moment_nm.assign(mesh_.size(), Vec3::Zero());
  touched_tri_.clear();
  tri_touched_.assign(mesh_.size(), 0);
  grid_n_ = {0, 0, 0};
  lists_valid_ = forces_valid_ = false;
}

void Engine::set_frame(const FrameMotion& motion) {
  frame_ = motion;
  if (frame_.vibration_direction.norm() > 0) frame_.vibration_direction.normalize();
  update_mesh_transform();
  lists_valid_ = forces_valid_ = energies_valid_ = false;
}

void Engine::update_frame(const FrameMotion& motion) {
  frame_ = motion;
  if (frame_.vibration_direction.norm() > 0) frame_.vibration_direction.normalize();
  update_mesh_transform();
}

double Engine::rayleigh_time_s() const {
  double t = INFINITY;
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    const Material& m = materials_.material(material_[i]);
    t = std::min(t, dem::rayleigh_time_s(radius_[i], materials_.scaled_youngs_modulus_pa(material_[i]),
                                         m.poisson_ratio, m.density_kg_per_m3));
  }
  return t;
}

void Engine::update_mesh_transform() {
  const double w = frame_.speed_rad_per_s;
  const double wv = 2.0 * std::numbers::pi * frame_.vibration_frequency_hz;
  const Vec3 u = frame_.vibration_amplitude_m * std::sin(wv * time_s_) * frame_.vibration_direction;
  const Vec3 u_dot = frame_.vibration_amplitude_m * wv * std::cos(wv * time_s_) * frame_.vibration_direction;
  const Vec3 u_ddot = -wv * wv * u;
  if (frame_.kind == FrameKind::inertial) {
    mesh_angle_ = w * time_s_;
    mesh_omega_ = w;
    mesh_u_ = u;
    mesh_u_dot_ = u_dot;
    frame_body_accel_ = opt_.gravity_m_per_s2;
  } else {
    mesh_angle_ = 0;
    mesh_omega_ = 0;
    mesh_u_ = Vec3::Zero();
    mesh_u_dot_ = Vec3::Zero();
    const double th = frame_.prescribed ? frame_.angle_rad + w * (time_s_ - frame_.since_s) : w * time_s_;
    const Vec3 origin_accel = frame_.prescribed ? frame_.origin_acceleration_m_per_s2 : u_ddot;
    // Inertial vectors seen in the frame: R(-theta) v.
    frame_body_accel_ = rot_z(std::cos(th), -std::sin(th), opt_.gravity_m_per_s2 - origin_accel);
  }
  const MeshPose pose = mesh_pose_at(time_s_);  // same arithmetic as the rebuild test's pose
  mesh_cos_ = pose.cos;
  mesh_sin_ = pose.sin;
  if (frame_.kind == FrameKind::inertial) mesh_u_ = pose.u;
}

Vec3 Engine::to_body(const Vec3& x) const {
  const Vec3& o = frame_.axis_origin_m;
  return o + rot_z(mesh_cos_, -mesh_sin_, x - o - mesh_u_);
}
Vec3 Engine::from_body(const Vec3& x) const {
  const Vec3& o = frame_.axis_origin_m;
  return o + rot_z(mesh_cos_, mesh_sin_, x - o) + mesh_u_;
}

std::vector<Vec3> Engine::wall_vertices_now() const {
  std::vector<Vec3> v;
  v.reserve(mesh_.vertices_m.size());
  for (const Vec3& x : mesh_.vertices_m) v.push_back(from_body(x));
  return v;
}

Vec3 Engine::min_image(Vec3 d) const {
  if (opt_.periodic_z) d.z() = wrap_z(d.z(), opt_.z_hi_m - opt_.z_lo_m);
  return d;
}

// ---------------------------------------------------------------------------------
// Cell grid over the particles; re-sorting and list building.

namespace {
struct CellGrid {
  Vec3 lo;
  double cell = 0;
  std::array<int, 3> n{1, 1, 1};
  bool periodic_z = false;
  std::vector<int> start, items, cell_of;
  long long count() const { return static_cast<long long>(n[0]) * n[1] * n[2]; }
  std::array<int, 3> coords(const Vec3& x) const {
    std::array<int, 3> c;
    for (int k = 0; k < 3; ++k) {
      int v = floor_int((x[k] - lo[k]) / cell);
      if (k == 2 && periodic_z) v = ((v % n[2]) + n[2]) % n[2];
      c[k] = std::clamp(v, 0, n[k] - 1);
    }
    return c;
  }
  int flat(const std::array<int, 3>& c) const { return (c[2] * n[1] + c[1]) * n[0] + c[0]; }
};

CellGrid make_grid(const std::vector<Vec3>& pos, double cell, bool periodic, double zlo, double zhi) {
  CellGrid g;
  g.periodic_z = periodic;
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (const Vec3& p : pos) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (pos.empty()) lo = hi = Vec3::Zero();
  // Keep the cell count bounded for sparse systems (cells never smaller than asked).
  const Vec3 ext = (hi - lo).cwiseMax(Vec3::Constant(cell));
  while ((ext.x() / cell + 1) * (ext.y() / cell + 1) * (ext.z() / cell + 1) > 8.0 * pos.size() + 1000) cell *= 1.26;
  g.cell = cell;
  g.lo = lo;
  for (int k = 0; k < 3; ++k) g.n[k] = std::max(1, static_cast<int>(std::floor((hi[k] - lo[k]) / cell)) + 1);
  if (periodic) {
    const double l = zhi - zlo;
    g.n[2] = std::max(1, static_cast<int>(std::floor(l / cell)));
    g.lo.z() = zlo;
    g.cell = cell;  // x, y use cell; z uses l / n[2] >= cell
  }
  return g;
}
}  // namespace

void Engine::resort() {
  const std::size_t n = pos_.size();
  const double cell = 2.0 * max_radius_ + opt_.skin_m;
  CellGrid g = make_grid(pos_, cell, false, 0, 0);
  // Cells in order along the axis with the most cells first (slowest), ties z, y, x: the
  // threads' contiguous ranges of particles (block_partition.hpp) then meet across the
  // smallest section (a thin periodic slice is cut across its width, not its length).
  std::array<int, 3> ax{2, 1, 0};
  std::stable_sort(ax.begin(), ax.end(), [&](int a, int b) { return g.n[a] > g.n[b]; });
  std::vector<int> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = g.coords(pos_[i]);
    key[i] = (c[ax[0]] * g.n[ax[1]] + c[ax[1]]) * g.n[ax[2]] + c[ax[2]];
  }
  std::vector<int> perm(n);  // new -> old
  for (std::size_t i = 0; i < n; ++i) perm[i] = static_cast<int>(i);
  std::stable_sort(perm.begin(), perm.end(), [&](int a, int b) { return key[a] < key[b]; });
  auto apply = [&](auto& v) {
    auto old = v;
    for (std::size_t i = 0; i < n; ++i) v[i] = old[perm[i]];
  };
  apply(pos_); apply(vel_); apply(omega_); apply(force_); apply(torque_);
  apply(body_build_); apply(radius_); apply(inv_mass_); apply(inv_inertia_);
  apply(mass_); apply(material_); apply(id_); apply(wall_slots_); apply(wall_count_);
  // Remap the pair history into the new numbering (kept in nbr_* with old indices).
  std::vector<int> inv(n);
  for (std::size_t i = 0; i < n; ++i) inv[perm[i]] = static_cast<int>(i);
  // Re-express the old list as (new_i, new_j, hist) with new_i < new_j, sorted.
  struct Entry { int a, b; ContactHistory h; };
  std::vector<Entry> entries;
  for (std::size_t oi = 0; oi + 1 < nbr_offset_.size(); ++oi)
    for (int p = nbr_offset_[oi]; p < nbr_offset_[oi + 1]; ++p) {
      const ContactHistory& h = pair_hist_[p];
      if (h.tangential_m.isZero(0) && h.tangential_energy_j == 0) continue;
      int a = inv[oi], b = inv[nbr_j_[p]];
      ContactHistory hh = h;
      if (a > b) { std::swap(a, b); hh.tangential_m = -hh.tangential_m; }
      entries.push_back({a, b, hh});
    }
  std::sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  nbr_offset_.assign(n + 1, 0);
  nbr_j_.clear();
  pair_hist_.clear();
  for (const Entry& e : entries) ++nbr_offset_[e.a + 1];
  for (std::size_t i = 0; i < n; ++i) nbr_offset_[i + 1] += nbr_offset_[i];
  for (const Entry& e : entries) { nbr_j_.push_back(e.b); pair_hist_.push_back(e.h); }
  ++stats_.resorts;
}

// The lists stay valid while no particle has moved more than half the skin relative to the
// cavity (body frame) since the build. For the pair list that suffices as well: the body
// frame differs from the integration frame by one rigid motion (the orbit and vibration of
// an inertial-frame cavity; nothing in a co-rotating frame), which changes no distance, so
// a pair's distance changes by at most the sum of its particles' body-frame displacements.
// The orbit alone (3 m/s at 0.1 m and 300 rpm) otherwise forced a build every 24 steps at
// E/100 (dt 2.66e-6 s) whatever the particles did.
void Engine::build_lists() {
  const std::size_t n = pos_.size();
  if (opt_.resort_interval > 0 && (builds_since_resort_ % opt_.resort_interval) == 0) resort();
  ++builds_since_resort_;
  const double cutoff_cell = 2.0 * max_radius_ + opt_.skin_m;
  CellGrid g = make_grid(pos_, cutoff_cell, opt_.periodic_z, opt_.z_lo_m, opt_.z_hi_m);
  if (opt_.periodic_z && g.n[2] < 3) g.n[2] = 1;  // too short for 3 cells: search all along z
  const double zcell = opt_.periodic_z ? (opt_.z_hi_m - opt_.z_lo_m) / g.n[2] : g.cell;
  auto coords = [&](const Vec3& x) {
    std::array<int, 3> c;
    for (int k = 0; k < 3; ++k) {
      const double cs = k == 2 ? zcell : g.cell;
      int v = floor_int((x[k] - g.lo[k]) / cs);
      if (k == 2 && opt_.periodic_z) v = ((v % g.n[2]) + g.n[2]) % g.n[2];
      c[k] = std::clamp(v, 0, g.n[k] - 1);
    }
    return c;
  };
  const long long ncell = g.count();
  std::vector<int> cell_of(n), start(ncell + 1, 0), items(n);
  for (std::size_t i = 0; i < n; ++i) { cell_of[i] = g.flat(coords(pos_[i])); ++start[cell_of[i] + 1]; }
  for (long long c = 0; c < ncell; ++c) start[c + 1] += start[c];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items[fill[cell_of[i]]++] = static_cast<int>(i);
  }

  // Old list (current numbering) for the history lookup.
  std::vector<int> old_offset = std::move(nbr_offset_), old_j = std::move(nbr_j_);
  std::vector<ContactHistory> old_hist = std::move(pair_hist_);
  if (old_offset.size() != n + 1) old_offset.assign(n + 1, 0);

  const int nt = thread_count();
  std::vector<std::vector<int>> local_j(nt), local_count(nt);
  std::vector<std::vector<ContactHistory>> local_h(nt);
  const std::ptrdiff_t nn = static_cast<std::ptrdiff_t>(n);
  const int zr = (opt_.periodic_z && g.n[2] < 3) ? 0 : 1;
#pragma omp parallel num_threads(nt) if (nn >= kParallelMin)
  {
    const int t = thread_id();
    const int tt = 
#ifdef _OPENMP
        omp_get_num_threads();
#else
        1;
#endif
    const std::ptrdiff_t b = nn * t / tt, e = nn * (t + 1) / tt;
    auto& lj = local_j[t];
    auto& lc = local_count[t];
    auto& lh = local_h[t];
    std::vector<int> tmp;
    for (std::ptrdiff_t i = b; i < e; ++i) {
      tmp.clear();
      const auto c = coords(pos_[i]);
      for (int dz = -zr; dz <= zr; ++dz) {
        int cz = c[2] + dz;
        if (opt_.periodic_z) {
          if (zr == 0) cz = 0;
          cz = ((cz % g.n[2]) + g.n[2]) % g.n[2];
          if (g.n[2] == 1 && dz != 0) continue;
          if (g.n[2] == 2 && dz == 1) continue;  // avoid visiting the same cell twice
        } else if (cz < 0 || cz >= g.n[2]) continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int cy = c[1] + dy;
          if (cy < 0 || cy >= g.n[1]) continue;
          for (int dx = -1; dx <= 1; ++dx) {
            const int cx = c[0] + dx;
            if (cx < 0 || cx >= g.n[0]) continue;
            const int cell = (cz * g.n[1] + cy) * g.n[0] + cx;
            for (int q = start[cell]; q < start[cell + 1]; ++q) {
              const int j = items[q];
              if (j <= i) continue;
              const double rc = radius_[i] + radius_[j] + opt_.skin_m;
              if (min_image(pos_[j] - pos_[i]).squaredNorm() < rc * rc) tmp.push_back(j);
            }
          }
        }
      }
      std::sort(tmp.begin(), tmp.end());
      lc.push_back(static_cast<int>(tmp.size()));
      const int* ob = old_j.data() + old_offset[i];
      const int* oe = old_j.data() + old_offset[i + 1];
      for (int j : tmp) {
        lj.push_back(j);
        const int* it = std::lower_bound(ob, oe, j);
        lh.push_back(it != oe && *it == j ? old_hist[it - old_j.data()] : ContactHistory{});
      }
    }
  }
  nbr_offset_.assign(n + 1, 0);
  std::size_t total = 0;
  for (int t = 0; t < nt; ++t) total += local_j[t].size();
  nbr_j_.reserve(total);
  pair_hist_.reserve(total);
  std::size_t i = 0;
  for (int t = 0; t < nt; ++t) {
    for (int c : local_count[t]) { nbr_offset_[i + 1] = nbr_offset_[i] + c; ++i; }
    nbr_j_.insert(nbr_j_.end(), local_j[t].begin(), local_j[t].end());
    pair_hist_.insert(pair_hist_.end(), local_h[t].begin(), local_h[t].end());
  }
  assert(i == n);
  pair_share_.assign(total, PairShare{Vec3::Zero(), Vec3::Zero()});
  pair_active_.assign(total, 1);  // the first force pass clears pairs that are not touching
  // Partner (transpose) lists in increasing pair order: fixed gather order.
  partner_offset_.assign(n + 1, 0);
  for (int j : nbr_j_) ++partner_offset_[j + 1];
  for (std::size_t k = 0; k < n; ++k) partner_offset_[k + 1] += partner_offset_[k];
  partner_pair_.assign(total, 0);
  pair_slot_.assign(total, 0);
  {
    std::vector<int> fill(partner_offset_.begin(), partner_offset_.end() - 1);
    for (std::size_t p = 0; p < total; ++p) {
      pair_slot_[p] = fill[nbr_j_[p]]++;
      partner_pair_[pair_slot_[p]] = static_cast<int>(p);
    }
  }
  stats_.neighbour_pairs = static_cast<long long>(total);

  // Wall candidates (body frame).
  cand_offset_.assign(n + 1, 0);
  cand_tri_.clear();
  if (!mesh_.triangles.empty()) {
    if (grid_n_[0] == 0) build_triangle_grid();
    std::vector<std::vector<int>> lt(nt), lcnt(nt);
#pragma omp parallel num_threads(nt) if (nn >= kParallelMin)
    {
      const int t = thread_id();
#ifdef _OPENMP
      const int tt = omp_get_num_threads();
#else
      const int tt = 1;
#endif
      const std::ptrdiff_t b = nn * t / tt, e = nn * (t + 1) / tt;
      for (std::ptrdiff_t k = b; k < e; ++k) {
        const Vec3 pb = to_body(pos_[k]);
        body_build_[k] = pb;
        int cnt = 0;
        std::array<int, 3> c;
        bool inside = true;
        for (int d = 0; d < 3; ++d) {
          c[d] = floor_int((pb[d] - grid_lo_[d]) / grid_cell_);
          if (c[d] < 0 || c[d] >= grid_n_[d]) inside = false;
        }
        if (inside) {
          const int cell = (c[2] * grid_n_[1] + c[1]) * grid_n_[0] + c[0];
          const double reach = radius_[k] + opt_.skin_m;
          for (int q = grid_offset_[cell]; q < grid_offset_[cell + 1]; ++q) {
            const int tri = grid_tri_[q];
            // Plane distance first (a lower bound of the distance to the triangle).
            if (std::abs(tri_normal_[tri].dot(pb) - tri_offset_m_[tri]) > reach * (1.0 + 1e-9)) continue;
            const auto& tv = mesh_.triangles[tri];
            const ClosestPoint cp = closest_point_on_triangle(pb, mesh_.vertices_m[tv[0]], mesh_.vertices_m[tv[1]],
                                                              mesh_.vertices_m[tv[2]]);
            if ((cp.point - pb).squaredNorm() < reach * reach) { lt[t].push_back(tri); ++cnt; }
          }
        }
        lcnt[t].push_back(cnt);
      }
    }
    std::size_t k = 0;
    for (int t = 0; t < nt; ++t) {
      for (int c : lcnt[t]) { cand_offset_[k + 1] = cand_offset_[k] + c; ++k; }
      cand_tri_.insert(cand_tri_.end(), lt[t].begin(), lt[t].end());
    }
  }
  if (mesh_.triangles.empty())  // (with walls, set with the wall candidates)
    for (std::size_t k = 0; k < n; ++k) body_build_[k] = to_body(pos_[k]);
  lists_valid_ = true;
  ++stats_.list_builds;
}

void Engine::build_triangle_grid() {
  // Uniform grid in the body frame; each triangle goes into every cell its box, grown by
  // the largest radius plus the skin, touches.
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (const Vec3& v : mesh_.vertices_m) { lo = lo.cwiseMin(v); hi = hi.cwiseMax(v); }
  const double grow = max_radius_ + opt_.skin_m;
  lo -= Vec3::Constant(grow);
  hi += Vec3::Constant(grow);
  double cell = std::max(2.0 * max_radius_ + opt_.skin_m, 1e-9);
  const Vec3 ext = hi - lo;
  while ((ext.x() / cell + 1) * (ext.y() / cell + 1) * (ext.z() / cell + 1) > 4e6) cell *= 1.26;
  grid_cell_ = cell;
  grid_lo_ = lo;
  for (int d = 0; d < 3; ++d) grid_n_[d] = std::max(1, static_cast<int>(std::ceil(ext[d] / cell)));
  const long long nc = static_cast<long long>(grid_n_[0]) * grid_n_[1] * grid_n_[2];
  std::vector<std::vector<int>> cells(nc);
  for (std::size_t t = 0; t < mesh_.size(); ++t) {
    const auto& tv = mesh_.triangles[t];
    Vec3 a = mesh_.vertices_m[tv[0]].cwiseMin(mesh_.vertices_m[tv[1]]).cwiseMin(mesh_.vertices_m[tv[2]]);
    Vec3 b = mesh_.vertices_m[tv[0]].cwiseMax(mesh_.vertices_m[tv[1]]).cwiseMax(mesh_.vertices_m[tv[2]]);
    a -= Vec3::Constant(grow);
    b += Vec3::Constant(grow);
    std::array<int, 3> c0, c1;
    for (int d = 0; d < 3; ++d) {
      c0[d] = std::clamp(static_cast<int>(std::floor((a[d] - lo[d]) / cell)), 0, grid_n_[d] - 1);
      c1[d] = std::clamp(static_cast<int>(std::floor((b[d] - lo[d]) / cell)), 0, grid_n_[d] - 1);
    }
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x)
          cells[(static_cast<long long>(z) * grid_n_[1] + y) * grid_n_[0] + x].push_back(static_cast<int>(t));
  }
  grid_offset_.assign(nc + 1, 0);
  grid_tri_.clear();
  for (long long c = 0; c < nc; ++c) {
    grid_offset_[c + 1] = grid_offset_[c] + static_cast<int>(cells[c].size());
    grid_tri_.insert(grid_tri_.end(), cells[c].begin(), cells[c].end());
  }
}

// ---------------------------------------------------------------------------------
// Forces.

void Engine::wall_forces(std::size_t i, ChunkSums& sums) {
  struct Hit { int tri; TriangleRegion region; Vec3 q; double dist; };
  Hit hits[32];
  int nh = 0;
  const Vec3 pb = to_body(pos_[i]);
  const double r = radius_[i];
  for (int q = cand_offset_[i]; q < cand_offset_[i + 1]; ++q) {
    const int tri = cand_tri_[q];
    // The closest point is no nearer than the triangle's plane: most candidates (within
    // the skin) are rejected by one dot product. The margin covers the round-off of the
    // plane distance, so no contact the exact test would find is skipped.
    if (std::abs(tri_normal_[tri].dot(pb) - tri_offset_m_[tri]) > r * (1.0 + 1e-9)) continue;
    const auto& tv = mesh_.triangles[tri];
    const ClosestPoint cp = closest_point_on_triangle(pb, mesh_.vertices_m[tv[0]], mesh_.vertices_m[tv[1]],
                                                      mesh_.vertices_m[tv[2]]);
    const double d2 = (pb - cp.point).squaredNorm();
    if (d2 < r * r && nh < 32) hits[nh++] = {tri, cp.region, cp.point, std::sqrt(d2)};
  }
  if (nh == 0 && wall_count_[i] == 0) return;  // near the wall, not touching it
  // Faces first, then edges, then vertices; an edge or vertex contact whose point lies on
  // a triangle already accepted is the same contact seen from a neighbour (shared edge or
  // vertex) or is covered by a face contact: it is dropped, so nothing counts twice.
  std::sort(hits, hits + nh, [](const Hit& a, const Hit& b) {
    return a.region != b.region ? a.region < b.region : a.tri < b.tri;
  });
  const double tol2 = std::pow(1e-9 * r + 1e-15, 2);
  int accepted[kWallSlots];
  int na = 0;
  for (int h = 0; h < nh && na < kWallSlots; ++h) {
    bool dup = false;
    if (hits[h].region != TriangleRegion::face)
      for (int a = 0; a < na && !dup; ++a) {
        const auto& tv = mesh_.triangles[hits[accepted[a]].tri];
        const ClosestPoint cp = closest_point_on_triangle(hits[h].q, mesh_.vertices_m[tv[0]], mesh_.vertices_m[tv[1]],
                                                          mesh_.vertices_m[tv[2]]);
        if ((cp.point - hits[h].q).squaredNorm() <= tol2) dup = true;
      }
    if (!dup) accepted[na++] = h;
  }
  // Match histories by triangle.
  std::array<WallSlot, kWallSlots> next;
  const auto& prev = wall_slots_[i];
  const int np = wall_count_[i];
  const double c = mesh_cos_, s = mesh_sin_;
  const PairConstants& pc = materials_.pair(material_[i], wall_material_);
  const Vec3 w_mesh(0, 0, mesh_omega_);
  Vec3 f_sum = Vec3::Zero(), t_sum = Vec3::Zero();
  for (int a = 0; a < na; ++a) {
    const Hit& h = hits[accepted[a]];
    WallSlot& slot = next[a];
    slot.triangle = h.tri;
    for (int p = 0; p < np; ++p)
      if (prev[p].triangle == h.tri) { slot.history = prev[p].history; break; }
    const Vec3 n = rot_z(c, s, (pb - h.q) / h.dist);
    const Vec3 point = from_body(h.q);
    const Vec3 lever = point - pos_[i];
    const Vec3 v_wall = w_mesh.cross(point - frame_.axis_origin_m - mesh_u_) + mesh_u_dot_;
    ContactGeometry g;
    g.normal = n;
    g.overlap_m = r - h.dist;
    g.v_rel_m_per_s = vel_[i] + omega_[i].cross(lever) - v_wall;
    g.omega_rel_rad_per_s = omega_[i] - w_mesh;
    g.r_star_m = r;
    g.m_star_kg = mass_[i];
    g.pair = &pc;
    const ContactForce f = law_->evaluate(g, slot.history, opt_.dt_s);
    f_sum += f.force_n;
    t_sum += lever.cross(f.force_n) + f.rolling_torque_nm;
    slot.point_m = point;
    slot.force_n = f.force_n;
    slot.rolling_torque_nm = f.rolling_torque_nm;
    sums.e_el += f.elastic_energy_j;
    sums.d_n += f.dissipated_normal_j;
    sums.d_f += f.dissipated_friction_j;
    sums.d_r += f.dissipated_rolling_j;
    sums.w_wall += (f.force_n.dot(v_wall) + f.rolling_torque_nm.dot(w_mesh)) * opt_.dt_s;
  }
  force_[i] += f_sum;
  torque_[i] += t_sum;
  for (int a = 0; a < na; ++a) wall_slots_[i][a] = next[a];
  wall_count_[i] = static_cast<unsigned char>(na);
}

Engine::MeshPose Engine::mesh_pose_at(double t) const {
  MeshPose p;
  if (frame_.kind != FrameKind::inertial) return p;
  const double wv = 2.0 * std::numbers::pi * frame_.vibration_frequency_hz;
  const double angle = frame_.speed_rad_per_s * t;
  p.cos = std::cos(angle);
  p.sin = std::sin(angle);
  p.u = frame_.vibration_amplitude_m * std::sin(wv * t) * frame_.vibration_direction;
  return p;
}

void Engine::compute_forces() {
  bool rebuild = false;
  force_pass(After::none, 1, rebuild);
  accumulate_wall_loads();
  forces_valid_ = true;
}

long long Engine::force_pass(After last_after, long long nsteps, bool& rebuild_needed, bool open_first) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(pos_.size());
  const std::ptrdiff_t nchunk = (n + kChunk - 1) / kChunk;
  chunk_.assign(nchunk, ChunkSums{});
  const double dt = opt_.dt_s;
  const bool walls = !mesh_.triangles.empty();
  const bool rot = frame_.kind == FrameKind::co_rotating;
  const bool periodic = opt_.periodic_z;
  const double w = frame_.speed_rad_per_s;
  const double w_dot = frame_.prescribed ? frame_.angular_acceleration_rad_per_s2 : 0.0;
  const double half_dt = 0.5 * dt;
  const Vec3 o = frame_.axis_origin_m;
  const int nmat = materials_.size();
  std::vector<const PairConstants*> pair_table(nmat * nmat, nullptr);
  for (int a = 0; a < nmat; ++a)
    for (int b = 0; b < nmat; ++b)
      if (materials_.has_pair(a, b)) pair_table[a * nmat + b] = &materials_.pair(a, b);
  // All particles of one material: every pair contact has the same constants.
  const PairConstants* uniform = nullptr;
  if (n > 0 && std::all_of(material_.begin(), material_.end(), [&](int m) { return m == material_[0]; }))
    uniform = pair_table[material_[0] * nmat + material_[0]];
  const double lim2 = 0.25 * opt_.skin_m * opt_.skin_m;
  const double z_lo = opt_.z_lo_m, z_len = opt_.z_hi_m - opt_.z_lo_m;
  // Drift by dt, wrapped into the periodic box along z.
  auto drift = [&](Vec3& x, const Vec3& v) {
    x += dt * v;
    if (periodic && (x.z() < z_lo || x.z() >= opt_.z_hi_m)) x.z() -= z_len * std::floor((x.z() - z_lo) / z_len);
  };

  Vec3* const pos = pos_.data();
  Vec3* const vel = vel_.data();
  Vec3* const omega = omega_.data();
  Vec3* const force = force_.data();
  Vec3* const torque = torque_.data();
  const double* const radius = radius_.data();
  const double* const inv_mass = inv_mass_.data();
  const int* const material = material_.data();
  const int* const nbr_offset = nbr_offset_.data();
  const int* const nbr_j = nbr_j_.data();
  ContactHistory* const hist = pair_hist_.data();
  PairShare* const share = pair_share_.data();
  const int* const slot = pair_slot_.data();
  unsigned char* const active = pair_active_.data();
  ChunkSums* const chunk = chunk_.data();
  std::atomic<long long> step_contacts{0};
  std::atomic<int> rebuild{0};
  TeamBarrier barrier;
  long long done = 0;
  bool stop = false;

// One parallel region for the steps up to the next list build: per step the pair pass,
// a barrier, the update pass, a barrier, the step's bookkeeping on thread 0, a barrier.
#pragma omp parallel if (n >= kParallelMin)
  {
#ifdef _OPENMP
  const int team = omp_get_num_threads(), tid = omp_get_thread_num();
#else
  const int team = 1, tid = 0;
#endif
  ContactBatch batch;  // per thread
  if (uniform)  // one material pair for every contact: its constants fill the batch once
    for (int k = 0; k < ContactBatch::kCap; ++k) batch.set_constants(k, *uniform);
// Each thread runs its own range of blocks (block_partition.hpp), rebalanced here from the
// times of the last region. Sums stay per block, so the bits do not depend on which
// thread ran which block.
  if (tid == 0) {
    blocks_.rebalance(nchunk, team);
    if (walls && keep_sums_) block_wall_.resize(nchunk);
  }
  barrier.wait(team);
  bool build_first = false;
  if (open_first) {
    // The first step's opening half kick and drift (the mesh pose is already the new
    // time's); a list build it makes due ends the region before any force evaluation.
    int flag = 0;
    for (std::ptrdiff_t c = blocks_.begin(tid); c < blocks_.end(tid); ++c) {
      const std::ptrdiff_t i_end = std::min(n, (c + 1) * kChunk);
      for (std::ptrdiff_t i = c * kChunk; i < i_end; ++i) {
        vel[i] += half_dt * inv_mass[i] * force[i];
        omega[i] += half_dt * inv_inertia_[i] * torque[i];
        drift(pos[i], vel[i]);
        if (min_image(to_body(pos[i]) - body_build_[i]).squaredNorm() > lim2) flag = 1;
      }
    }
    if (flag || !lists_valid_) rebuild.store(1, std::memory_order_relaxed);
    barrier.wait(team);
    build_first = rebuild.load(std::memory_order_relaxed) != 0;  // the same on every thread
  }
  if (!build_first)
  for (long long step = 0;; ++step) {
  const After after = step + 1 == nsteps ? last_after : After::kick_drift;
  // Wall contacts listed per block for the step's wall-load sums (end_of_step).
  const bool collect_walls = walls && keep_sums_ && after != After::none;
  // Kicks of the fused update: the closing half of this step plus the opening half of the
  // next (kick_drift), or the closing half only (half_kick).
  const double kick = after == After::kick_drift ? dt : 0.5 * dt;
  const MeshPose next = mesh_pose_at(time_s_ + dt);  // pose at the drifted positions' time
  long long contacts = 0;
  int flag = 0;
  for (std::ptrdiff_t c = blocks_.begin(tid); c < blocks_.end(tid); ++c) {
    const BlockTimer timer(blocks_, c);
    ChunkSums cs;
    const std::ptrdiff_t i_end = std::min(n, (c + 1) * kChunk);
    {
      // Contacts in batches (ContactBatch, ContactLaw::evaluate_batch): (1) the distance
      // test of every listed pair, touching pairs appended to the batch without a branch
      // (about a third of the listed pairs touch, in no predictable pattern); (2) per full
      // batch, gather of the bodies' state, the law's batch evaluation, then the results
      // added to the owners in pair order (the order and arithmetic of a per-pair loop).
      const std::ptrdiff_t i_begin = c * kChunk;
      for (std::ptrdiff_t i = i_begin; i < i_end; ++i) {
        force[i] = Vec3::Zero();
        torque[i] = Vec3::Zero();
      }
      auto flush = [&](int nb) {
        if (nb == 0) return;
        batch.n = nb;
        bool any_rolling = false;
        constexpr int kAhead = 6;  // partners' state is scattered: fetch a few contacts ahead
        for (int k = 0; k < std::min(nb, kAhead); ++k) {
          __builtin_prefetch(&vel[batch.partner[k]]);
          __builtin_prefetch(&omega[batch.partner[k]]);
          __builtin_prefetch(&hist[batch.pair[k]]);
        }
        for (int k = 0; k < nb; ++k) {
          if (k + kAhead < nb) {
            __builtin_prefetch(&vel[batch.partner[k + kAhead]]);
            __builtin_prefetch(&omega[batch.partner[k + kAhead]]);
            __builtin_prefetch(&hist[batch.pair[k + kAhead]]);
          }
          const int i = batch.owner[k], j = batch.partner[k], p = batch.pair[k];
          batch.ri[k] = radius[i];
          batch.rj[k] = radius[j];
          batch.inv_mi[k] = inv_mass[i];
          batch.inv_mj[k] = inv_mass[j];
          batch.vix[k] = vel[i].x(); batch.viy[k] = vel[i].y(); batch.viz[k] = vel[i].z();
          batch.vjx[k] = vel[j].x(); batch.vjy[k] = vel[j].y(); batch.vjz[k] = vel[j].z();
          batch.wix[k] = omega[i].x(); batch.wiy[k] = omega[i].y(); batch.wiz[k] = omega[i].z();
          batch.wjx[k] = omega[j].x(); batch.wjy[k] = omega[j].y(); batch.wjz[k] = omega[j].z();
          const ContactHistory& h = hist[p];
          batch.hx[k] = h.tangential_m.x(); batch.hy[k] = h.tangential_m.y(); batch.hz[k] = h.tangential_m.z();
          batch.he[k] = h.tangential_energy_j;
          if (uniform) continue;  // constants filled once, at the start of the region
          const PairConstants& pc = *pair_table[material[i] * nmat + material[j]];  // checked in initialise_energy
          batch.set_constants(k, pc);
          any_rolling |= pc.rolling_friction > 0;
        }
        batch.any_rolling = uniform ? uniform->rolling_friction > 0 : any_rolling;
        law_->evaluate_batch(batch, dt);
        // The owner's sums stay in registers while its contacts follow one another.
        int cur = batch.owner[0];
        double fx = force[cur].x(), fy = force[cur].y(), fz = force[cur].z();
        double tx = torque[cur].x(), ty = torque[cur].y(), tz = torque[cur].z();
        for (int k = 0; k < nb; ++k) {
          const int i = batch.owner[k], p = batch.pair[k];
          if (i != cur) {
            force[cur] = Vec3(fx, fy, fz);
            torque[cur] = Vec3(tx, ty, tz);
            cur = i;
            fx = force[i].x(); fy = force[i].y(); fz = force[i].z();
            tx = torque[i].x(); ty = torque[i].y(); tz = torque[i].z();
          }
          ContactHistory& h = hist[p];
          h.tangential_m = Vec3(batch.hx[k], batch.hy[k], batch.hz[k]);
          h.tangential_energy_j = batch.he[k];
          fx += batch.fx[k]; fy += batch.fy[k]; fz += batch.fz[k];
          tx += batch.tix[k]; ty += batch.tiy[k]; tz += batch.tiz[k];
          PairShare& sh = share[slot[p]];
          sh.force_n = Vec3(-batch.fx[k], -batch.fy[k], -batch.fz[k]);
          sh.torque_nm = Vec3(batch.tjx[k], batch.tjy[k], batch.tjz[k]);
          cs.e_el += batch.e_el[k];
          cs.d_n += batch.d_n[k];
          cs.d_f += batch.d_f[k];
          cs.d_r += batch.d_r[k];
        }
        force[cur] = Vec3(fx, fy, fz);
        torque[cur] = Vec3(tx, ty, tz);
        contacts += nb;
      };
      int nb = 0;
      for (std::ptrdiff_t i = i_begin; i < i_end; ++i) {
        const double xx = pos[i].x(), xy = pos[i].y(), xz = pos[i].z();
        const double ri = radius[i];
        const int p_end = nbr_offset[i + 1];
        for (int p = nbr_offset[i]; p < p_end; ++p) {
          const int j = nbr_j[p];
          const double dx = xx - pos[j].x(), dy = xy - pos[j].y();
          double dz = xz - pos[j].z();
          if (periodic) dz = wrap_z(dz, z_len);
          const double rs = ri + radius[j];
          const double dist2 = dx * dx + dy * dy + dz * dz;
          const bool touch = dist2 < rs * rs;
          batch.pair[nb] = p;
          batch.owner[nb] = static_cast<int>(i);
          batch.partner[nb] = j;
          batch.dx[nb] = dx;
          batch.dy[nb] = dy;
          batch.dz[nb] = dz;
          batch.dist2[nb] = dist2;
          nb += touch;
          // Only pairs that were touching need clearing: most listed pairs are not in
          // contact, and not writing them saves most of the loop's memory traffic.
          const unsigned char was = active[p];
          active[p] = touch;
          if (was & !touch) {
            hist[p] = ContactHistory{};
            share[slot[p]] = PairShare{Vec3::Zero(), Vec3::Zero()};
          }
          if (nb == ContactBatch::kCap) {
            flush(nb);
            nb = 0;
          }
        }
      }
      flush(nb);
    }
    chunk[c] = cs;
  }
  step_contacts.fetch_add(contacts, std::memory_order_relaxed);
  barrier.wait(team);

  for (std::ptrdiff_t c = blocks_.begin(tid); c < blocks_.end(tid); ++c) {
    const BlockTimer timer(blocks_, c);
    // A local copy, written back once: neighbouring blocks run on other threads, and
    // per-particle updates of a shared cache line would bounce it between cores.
    ChunkSums cs = chunk[c];
    if (collect_walls) block_wall_[c].clear();
    const std::ptrdiff_t i_end = std::min(n, (c + 1) * kChunk);
    for (std::ptrdiff_t i = c * kChunk; i < i_end; ++i) {
      Vec3 f = force[i], tq = torque[i];
      for (int q = partner_offset_[i]; q < partner_offset_[i + 1]; ++q) {  // zero when not touching
        f += share[q].force_n;
        tq += share[q].torque_nm;
      }
      force[i] = f;
      torque[i] = tq;
      if (walls) {
        // A particle's wall slots are far apart in memory: fetch those a few particles on.
        constexpr std::ptrdiff_t kWallAhead = 4;
        if (i + kWallAhead < i_end && wall_count_[i + kWallAhead] != 0) __builtin_prefetch(&wall_slots_[i + kWallAhead]);
        if (cand_offset_[i] != cand_offset_[i + 1] || wall_count_[i] != 0) wall_forces(i, cs);
        if (collect_walls)
          for (int a = 0; a < wall_count_[i]; ++a) block_wall_[c].push_back(wall_load_entry(wall_slots_[i][a]));
      }
      // Body forces: gravity (turned into the frame) and fictitious forces.
      Vec3 a_body = frame_body_accel_;
      if (rot) {
        const Vec3 r = pos[i] - o;
        a_body += Vec3(w * w * r.x(), w * w * r.y(), 0.0) + Vec3(2.0 * w * vel[i].y(), -2.0 * w * vel[i].x(), 0.0);
        // Euler force -w' z x r of a frame whose speed changes (prescribed frames only).
        a_body += Vec3(w_dot * r.y(), -w_dot * r.x(), 0.0);
        // Spin relative to the frame: I dw/dt = T - I (W x w) - I W' (W x w does no work).
        torque[i] -= Vec3(-w * omega[i].y(), w * omega[i].x(), w_dot) / inv_inertia_[i];
      }
      force[i] += mass_[i] * a_body;
      cs.w_body += mass_[i] * a_body.dot(vel[i]) * dt;
      if (after == After::none) continue;
      // Velocity Verlet: the closing half kick of this step (plus the next opening one).
      vel[i] += kick * inv_mass[i] * force[i];
      omega[i] += kick * inv_inertia_[i] * torque[i];
      if (after != After::kick_drift) continue;
      drift(pos[i], vel[i]);
      // Displacement relative to the cavity since the build, for both lists (see build_lists).
      const Vec3 pb = o + rot_z(next.cos, -next.sin, pos[i] - o - next.u);
      if (min_image(pb - body_build_[i]).squaredNorm() > lim2) flag = 1;
    }
    chunk[c] = cs;
  }
  if (flag) rebuild.store(1, std::memory_order_relaxed);
  barrier.wait(team);
  if (tid == 0) {
    end_of_step(after);
    stats_.pair_contacts = step_contacts.exchange(0, std::memory_order_relaxed);
    done = step + 1;
    stop = done == nsteps || rebuild.load(std::memory_order_relaxed) != 0;
  }
  barrier.wait(team);
  if (stop) break;
  }  // steps
  }  // omp parallel
  rebuild_needed = rebuild.load() != 0;
  return done;
}

void Engine::end_of_step(After after) {
  // Chunk sums in chunk order: the same bits for any thread count.
  double e_el = 0;
  ChunkSums sum;
  for (const ChunkSums& cs : chunk_) {
    e_el += cs.e_el;
    sum.d_n += cs.d_n; sum.d_f += cs.d_f; sum.d_r += cs.d_r; sum.w_wall += cs.w_wall; sum.w_body += cs.w_body;
  }
  elastic_now_j_ = e_el;
  if (after == After::none) return;
  acc_.dissipated_normal_j += sum.d_n;
  acc_.dissipated_friction_j += sum.d_f;
  acc_.dissipated_rolling_j += sum.d_r;
  acc_.wall_work_j += sum.w_wall;
  acc_.body_work_j += sum.w_body;
  if (keep_sums_ && !mesh_.triangles.empty()) add_to_wall_load_sums();
  if (after == After::kick_drift) {  // positions drifted to the next step's time
    time_s_ += opt_.dt_s;
    update_mesh_transform();
  }
}

Engine::WallLoadEntry Engine::wall_load_entry(const WallSlot& ws) const {
  const Vec3 f = -ws.force_n;
  const Vec3 centroid = from_body(tri_centroid_[ws.triangle]);
  return {ws.triangle, f, (ws.point_m - centroid).cross(f) - ws.rolling_torque_nm,
          (ws.point_m - frame_.axis_origin_m).cross(f) - ws.rolling_torque_nm};
}

void Engine::clear_wall_loads() {
  // Only the triangles touched last time hold values: clear those, not the whole mesh.
  for (int t : touched_tri_) {
    loads_.force_n[t] = loads_.moment_nm[t] = Vec3::Zero();
    tri_touched_[t] = 0;
  }
  touched_tri_.clear();
  loads_.total_force_n.setZero();
  loads_.total_moment_nm.setZero();
  stats_.wall_contacts = 0;
}

void Engine::add_wall_load(const WallLoadEntry& e) {
  if (!tri_touched_[e.triangle]) {
    tri_touched_[e.triangle] = 1;
    touched_tri_.push_back(e.triangle);
  }
  loads_.force_n[e.triangle] += e.force_n;
  loads_.moment_nm[e.triangle] += e.moment_centroid_nm;
  loads_.total_force_n += e.force_n;
  loads_.total_moment_nm += e.moment_origin_nm;
  ++stats_.wall_contacts;
}

void Engine::accumulate_wall_loads() {
  if (mesh_.triangles.empty()) return;
  clear_wall_loads();
  for (std::size_t i = 0; i < pos_.size(); ++i)
    for (int s = 0; s < wall_count_[i]; ++s) add_wall_load(wall_load_entry(wall_slots_[i][s]));
}

void Engine::keep_wall_load_sums(bool on, bool per_triangle) {
  keep_sums_ = on;
  sums_per_triangle_ = on && per_triangle;
  reset_wall_load_sums();
}

void Engine::reset_wall_load_sums() {
  load_sums_.force_n.assign(sums_per_triangle_ ? mesh_.size() : 0, Vec3::Zero());
  load_sums_.moment_nm.assign(sums_per_triangle_ ? mesh_.size() : 0, Vec3::Zero());
  load_sums_.total_force_n.setZero();
  load_sums_.total_moment_nm.setZero();
  load_sum_steps_ = 0;
}

void Engine::add_to_wall_load_sums() {
  // The blocks' wall contacts of this step (listed by the threads in force_pass), in block
  // order: the particle order of accumulate_wall_loads, so the same sums and bits, without
  // thread 0 reading every particle's wall slots (the other core's, on two threads).
  clear_wall_loads();
  for (const auto& list : block_wall_)
    for (const WallLoadEntry& e : list) add_wall_load(e);
  load_sums_.total_force_n += loads_.total_force_n;
  load_sums_.total_moment_nm += loads_.total_moment_nm;
  if (sums_per_triangle_) {
    if (load_sums_.force_n.size() != mesh_.size()) reset_wall_load_sums();  // walls replaced
    for (int t : touched_tri_) {
      load_sums_.force_n[t] += loads_.force_n[t];
      load_sums_.moment_nm[t] += loads_.moment_nm[t];
    }
  }
  ++load_sum_steps_;
}

void Engine::initialise_energy() {
  // Every material pair that can meet needs coefficients (throws naming the pair).
  std::vector<char> present(materials_.size(), 0);
  for (int m : material_) present[m] = 1;
  for (int a = 0; a < materials_.size(); ++a) {
    if (!present[a]) continue;
    for (int b = 0; b < materials_.size(); ++b)
      if (present[b]) (void)materials_.pair(a, b);
    if (!mesh_.triangles.empty()) (void)materials_.pair(a, wall_material_);
  }
  if (!lists_valid_) build_lists();
  if (!forces_valid_) compute_forces();
  if (!have_mech0_) {
    acc_ = Energies{};
    Energies e = energies();
    mech0_ = e.mechanical_j();
    have_mech0_ = true;
  }
}

void Engine::step(long long nsteps) {
  const double dt = opt_.dt_s;
  initialise_energy();
  energies_valid_ = false;
  if (nsteps <= 0) return;
  const bool walls = !mesh_.triangles.empty();
  // The steps run in force_pass until a list build is due (the first one opens with its
  // half kick and drift, in the same parallel region; the rebuild test uses the mesh pose
  // at the new time; the last step ends with the closing half kick only).
  time_s_ += dt;
  update_mesh_transform();
  bool open = true;
  for (long long s = 0; s < nsteps;) {
    bool rebuild = false;
    s += force_pass(After::half_kick, nsteps - s, rebuild, open);
    open = false;
    if (rebuild) build_lists();
  }
  // Loads of the last step (the forces the state now holds); with the sums kept, end_of_step
  // has just accumulated them.
  if (!(keep_sums_ && walls)) accumulate_wall_loads();
  forces_valid_ = true;
}

Energies Engine::energies() {
  if (!forces_valid_) {
    if (!lists_valid_) build_lists();
    compute_forces();
  }
  Energies e = acc_;
  e.kinetic_translational_j = e.kinetic_rotational_j = 0;
  for (std::size_t i = 0; i < pos_.size(); ++i) {
    e.kinetic_translational_j += 0.5 * mass_[i] * vel_[i].squaredNorm();
    e.kinetic_rotational_j += 0.5 * omega_[i].squaredNorm() / inv_inertia_[i];
  }
  e.elastic_j = elastic_now_j_;
  return e;
}

double Engine::energy_balance_residual_j() {
  initialise_energy();
  const Energies e = energies();
  return e.mechanical_j() - mech0_ - e.wall_work_j - e.body_work_j + e.dissipated_total_j();
}

std::vector<PairContact> Engine::pair_contacts() const {
  std::vector<PairContact> out;
  for (std::size_t i = 0; i + 1 < nbr_offset_.size(); ++i)
    for (int p = nbr_offset_[i]; p < nbr_offset_[i + 1]; ++p) {
      const int j = nbr_j_[p];
      const Vec3 d = min_image(pos_[i] - pos_[j]);
      const double rs = radius_[i] + radius_[j];
      if (d.squaredNorm() >= rs * rs || !pair_active_[p]) continue;
      const double dist = d.norm();
      const Vec3 nrm = d / dist;
      const double overlap = rs - dist;
      out.push_back({id_[i], id_[j], pos_[i] - (radius_[i] - 0.5 * overlap) * nrm, -pair_share_[pair_slot_[p]].force_n});
    }
  return out;
}

std::vector<WallContact> Engine::wall_contacts() const {
  std::vector<WallContact> out;
  for (std::size_t i = 0; i < pos_.size(); ++i)
    for (int s = 0; s < wall_count_[i]; ++s)
      out.push_back({id_[i], wall_slots_[i][s].triangle, wall_slots_[i][s].point_m, -wall_slots_[i][s].force_n});
  return out;
}

}  // namespace pdrig::sim::dem
