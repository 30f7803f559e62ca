// Neighbour search of the DEM engine (docs/model.md section 3): linked cells (cell_grid.hpp)
// give each particle's list partners within the contact distance plus the skin, the
// triangle grid (triangle_grid.hpp) its wall candidates; a periodic re-sort keeps
// particles that are close in space close in memory. Contact histories survive both.
#include <algorithm>
#include <numeric>

#include "sim/dem/cell_grid.hpp"
#include "sim/dem/engine.hpp"
#include "sim/dem/thread_team.hpp"

namespace pdrig::sim::dem {

// The lists stay valid while no particle has moved more than half the skin relative to the
// cavity (body frame) since the build. For the pair list that suffices as well: the body
// frame differs from the integration frame by one rigid motion (the orbit and vibration of
// an inertial-frame cavity; nothing in a co-rotating frame), which changes no distance, so
// a pair's distance changes by at most the sum of its particles' body-frame displacements.
// The orbit alone (3 m/s at 0.1 m and 300 rpm) otherwise forced a build every 24 steps at
// E/100 (dt 2.66e-6 s) whatever the particles did.
void Engine::build_lists() {
  if (opt_.resort_interval > 0 && (builds_since_resort_ % opt_.resort_interval) == 0) resort();
  ++builds_since_resort_;
  // The old list (current numbering) for the history lookup; none if particles were added.
  PairList old = std::move(pairs_);
  if (old.offset.size() != pos_.size() + 1) old = PairList{};
  pairs_ = PairList{};
  pairs_.assemble(find_pairs(old), pos_.size(), rolling_);
  stats_.neighbour_pairs = static_cast<long long>(pairs_.size());
  find_wall_candidates();
  lists_valid_ = true;
  ++stats_.list_builds;
}

// Each thread lists the partners j > i of its range of particles i within the contact
// distance plus the skin, sorted, each with the history it had in the old list.
std::vector<PairList::Part> Engine::find_pairs(const PairList& old) const {
  CellGrid g = CellGrid::around(pos_, 2.0 * max_radius_ + opt_.skin_m, z_);
  g.bin(pos_);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(pos_.size());
  std::vector<PairList::Part> parts(max_team_size());
#pragma omp parallel num_threads(static_cast<int>(parts.size())) if (n >= kParallelMin)
  {
    const Range r = static_range(n, team_rank(), team_size());
    PairList::Part& part = parts[team_rank()];
    std::vector<int> found;
    int cells[27];
    for (std::ptrdiff_t i = r.begin; i < r.end; ++i) {
      found.clear();
      const int nc = g.neighbour_cells(g.coords(pos_[i]), cells);
      for (int k = 0; k < nc; ++k)
        for (int q = g.start[cells[k]]; q < g.start[cells[k] + 1]; ++q) {
          const int j = g.items[q];
          if (j <= i) continue;
          const double rc = radius_[i] + radius_[j] + opt_.skin_m;
          if (z_.min_image(Vec3(pos_[j] - pos_[i])).squaredNorm() < rc * rc) found.push_back(j);
        }
      std::sort(found.begin(), found.end());
      part.count.push_back(static_cast<int>(found.size()));
      for (int j : found) {
        part.j.push_back(j);
        part.history.push_back(old.history_of(i, j));
      }
    }
  }
  return parts;
}

// The body-frame positions of the build (the reference of the rebuild test) and each
// particle's wall candidates: the triangles of its cell within its radius plus the skin.
void Engine::find_wall_candidates() {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(pos_.size());
  const bool walls = !mesh_.triangles.empty();
  if (walls && !tri_grid_.built()) tri_grid_.build(mesh_, max_radius_ + opt_.skin_m, 2.0 * max_radius_ + opt_.skin_m);
  const int nt = max_team_size();
  std::vector<std::vector<int>> tris(nt), counts(nt);
#pragma omp parallel num_threads(nt) if (n >= kParallelMin)
  {
    const Range r = static_range(n, team_rank(), team_size());
    auto& lt = tris[team_rank()];
    auto& lc = counts[team_rank()];
    for (std::ptrdiff_t k = r.begin; k < r.end; ++k) {
      const Vec3 pb = to_body(pos_[k]);
      body_build_[k] = pb;
      if (!walls) continue;
      int cnt = 0;
      const long long cell = tri_grid_.cell_of(pb);
      if (cell >= 0) {
        const double reach = radius_[k] + opt_.skin_m;
        for (int tri : tri_grid_.triangles_in(cell)) {
          if (beyond_plane(tri, pb, reach)) continue;
          if ((closest_on(tri, pb).point - pb).squaredNorm() < reach * reach) { lt.push_back(tri); ++cnt; }
        }
      }
      lc.push_back(cnt);
    }
  }
  cand_offset_.assign(n + 1, 0);
  cand_tri_.clear();
  if (!walls) return;
  std::size_t k = 0;
  for (int t = 0; t < nt; ++t) {
    for (int c : counts[t]) { cand_offset_[k + 1] = cand_offset_[k] + c; ++k; }
    cand_tri_.insert(cand_tri_.end(), tris[t].begin(), tris[t].end());
  }
}

void Engine::resort() {
  const std::size_t n = pos_.size();
  const CellGrid g = CellGrid::around(pos_, 2.0 * max_radius_ + opt_.skin_m, PeriodicAxis{});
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
  std::iota(perm.begin(), perm.end(), 0);
  std::stable_sort(perm.begin(), perm.end(), [&](int a, int b) { return key[a] < key[b]; });
  auto apply = [&](auto& v) {
    auto old = v;
    for (std::size_t i = 0; i < n; ++i) v[i] = old[perm[i]];
  };
  apply(pos_); apply(vel_); apply(omega_); apply(force_); apply(torque_);
  apply(body_build_); apply(radius_); apply(inv_mass_); apply(inv_inertia_);
  apply(mass_); apply(material_); apply(id_); apply(wall_slots_); apply(wall_count_);
  std::vector<int> new_index(n);  // old -> new
  for (std::size_t i = 0; i < n; ++i) new_index[perm[i]] = static_cast<int>(i);
  pairs_.renumber(new_index);
  ++stats_.resorts;
}

}  // namespace pdrig::sim::dem
