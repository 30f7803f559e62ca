// Particle-wall contacts of the DEM engine (docs/model.md sections 3-4): a sphere touches a
// triangle where the closest point of the triangle (sphere_triangle.hpp) lies within its
// radius; the contact acts along the line from that point to the centre, with the wall's
// velocity at the point (rigid motion of the mesh) and a tangential history per triangle.
// Also the loads these contacts put on the triangles (wall_load_book.hpp).
#include <algorithm>
#include <cmath>

#include "sim/dem/engine.hpp"

namespace pdrig::sim::dem {

// The candidates (listed at the build) that the sphere now touches, body frame.
int Engine::find_wall_hits(std::size_t i, const Vec3& pb, WallHit (&hits)[kMaxWallHits]) const {
  int nh = 0;
  const double r = radius_[i];
  for (int q = cand_offset_[i]; q < cand_offset_[i + 1]; ++q) {
    const int tri = cand_tri_[q];
    if (beyond_plane(tri, pb, r)) continue;
    const ClosestPoint cp = closest_on(tri, pb);
    const double d2 = (pb - cp.point).squaredNorm();
    if (d2 < r * r && nh < kMaxWallHits) hits[nh++] = {tri, cp.region, cp.point, std::sqrt(d2)};
  }
  return nh;
}

// Faces first, then edges, then vertices (hits sorted so). An edge or vertex contact whose
// point lies on a triangle already accepted is, where the surface there is flat or bends
// away from the sphere (a convex edge), the same contact seen from a neighbour or one
// covered by the neighbour's face contact: it is dropped, so nothing counts twice. Where
// the neighbour bends towards the sphere (a concave edge: the inside of the faceted
// cavity, whose facets meet at 180 - 360/N degrees), it is the contact of a second wall
// and is kept: dropping it made the contact vanish with its full overlap as the centre
// crossed the edge's normal plane (and reappear on the way back), a jump of the Hertz
// energy without work at every facet crossing (about 1e-7 J for a 2 mm tungsten sphere
// pressed at 1100 m/s^2 at E/1000; test DemEnergy.a_sphere_sliding_across_a_concave_edge_conserves_energy).
// Kept, the force is continuous: the edge contact's distance equals the face contact's
// at the face's boundary and grows past it. Returns the accepted hits' indices, at most
// kWallSlots.
int Engine::drop_repeated_hits(const WallHit* hits, int nh, const Vec3& x_body, double radius_m,
                               int (&accepted)[kWallSlots]) const {
  const double tol2 = std::pow(1e-9 * radius_m + 1e-15, 2);
  int na = 0;
  for (int h = 0; h < nh && na < kWallSlots; ++h) {
    bool dup = false;
    if (hits[h].region != TriangleRegion::face)
      for (int a = 0; a < na && !dup; ++a) {
        const WallHit& acc = hits[accepted[a]];
        if ((closest_on(acc.tri, hits[h].q).point - hits[h].q).squaredNorm() > tol2) continue;  // not on it
        dup = (acc.q - hits[h].q).squaredNorm() <= tol2 || !bends_towards(hits[h].tri, acc.tri, x_body, radius_m);
      }
    if (!dup) accepted[na++] = h;
  }
  return na;
}

// Whether triangle `other` rises out of triangle `tri`'s plane on the side of the point x
// (by more than 1e-6 of the radius, far above the round-off of coplanar neighbours): the
// edge they share is concave as seen from x.
bool Engine::bends_towards(int tri, int other, const Vec3& x_body, double radius_m) const {
  const double side = tri_normal_[tri].dot(x_body) - tri_offset_m_[tri];
  const double tol = 1e-6 * radius_m;
  for (int v : mesh_.triangles[other]) {
    const double h = tri_normal_[tri].dot(mesh_.vertices_m[v]) - tri_offset_m_[tri];
    if ((side > 0 ? h : -h) > tol) return true;
  }
  return false;
}

void Engine::wall_forces(std::size_t i, BlockSums& sums) {
  WallHit hits[kMaxWallHits];
  const Vec3 pb = to_body(pos_[i]);
  const int nh = find_wall_hits(i, pb, hits);
  if (nh == 0 && wall_count_[i] == 0) return;  // near the wall, not touching it
  std::sort(hits, hits + nh, [](const WallHit& a, const WallHit& b) {
    return a.region != b.region ? a.region < b.region : a.tri < b.tri;
  });
  const double r = radius_[i];
  int accepted[kWallSlots];
  const int na = drop_repeated_hits(hits, nh, pb, r, accepted);
  // Histories matched by triangle.
  std::array<WallSlot, kWallSlots> next;
  const auto& prev = wall_slots_[i];
  const int np = wall_count_[i];
  const PairConstants& pc = materials_.pair(material_[i], wall_material_);
  const Vec3 w_mesh(0, 0, mesh_omega_);
  Vec3 f_sum = Vec3::Zero(), t_sum = Vec3::Zero(), m_r_sum = Vec3::Zero();
  for (int a = 0; a < na; ++a) {
    const WallHit& h = hits[accepted[a]];
    WallSlot& slot = next[a];
    slot.triangle = h.tri;
    for (int p = 0; p < np; ++p)
      if (prev[p].triangle == h.tri) { slot.history = prev[p].history; break; }
    const Vec3 n = rot_z(pose_.cos, pose_.sin, (pb - h.q) / h.dist);
    const Vec3 point = from_body(h.q);
    const Vec3 lever = point - pos_[i];
    Vec3 v_wall = w_mesh.cross(point - frame_.axis_origin_m - pose_.u) + mesh_u_dot_;
    if (!wall_v_.empty()) v_wall += rot_z(pose_.cos, pose_.sin, wall_velocity_body(h.tri, h.q));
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
    // The rolling book's wall part, +M_r . w_wall dt; the update pass books -M_r . w_n dt
    // with the particle's full-step spin w_n (integrator.cpp).
    m_r_sum += f.rolling_torque_nm;
    sums.d_r += f.rolling_torque_nm.dot(w_mesh) * opt_.dt_s;
    sums.w_wall += (f.force_n.dot(v_wall) + f.rolling_torque_nm.dot(w_mesh)) * opt_.dt_s;
  }
  force_[i] += f_sum;
  torque_[i] += t_sum;
  if (rolling_) rolling_torque_[i] += m_r_sum;
  for (int a = 0; a < na; ++a) wall_slots_[i][a] = next[a];
  wall_count_[i] = static_cast<unsigned char>(na);
}

// Velocity of a deforming wall at point q of triangle tri (body frame): the vertices'
// velocities weighted by q's barycentric coordinates (the wall moves linearly in between).
Vec3 Engine::wall_velocity_body(int tri, const Vec3& q) const {
  const auto& tv = mesh_.triangles[tri];
  const Vec3& a = mesh_.vertices_m[tv[0]];
  const Vec3 e1 = mesh_.vertices_m[tv[1]] - a, e2 = mesh_.vertices_m[tv[2]] - a, d = q - a;
  const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2), det = d11 * d22 - d12 * d12;
  const double b1 = (d22 * e1.dot(d) - d12 * e2.dot(d)) / det, b2 = (d11 * e2.dot(d) - d12 * e1.dot(d)) / det;
  return (1.0 - b1 - b2) * wall_v_[tv[0]] + b1 * wall_v_[tv[1]] + b2 * wall_v_[tv[2]];
}

// One wall contact's load on its triangle: the reaction of the force on the particle,
// its moment about the triangle's centroid and about the axis origin (for the resultant).
WallLoadEntry Engine::wall_load_entry(const WallSlot& ws) const {
  const Vec3 f = -ws.force_n;
  const Vec3 centroid = from_body(tri_centroid_[ws.triangle]);
  return {ws.triangle, f, (ws.point_m - centroid).cross(f) - ws.rolling_torque_nm,
          (ws.point_m - frame_.axis_origin_m).cross(f) - ws.rolling_torque_nm};
}

void Engine::accumulate_wall_loads() {
  if (mesh_.triangles.empty()) return;
  wall_book_.begin();
  for (std::size_t i = 0; i < pos_.size(); ++i)
    for (int s = 0; s < wall_count_[i]; ++s) wall_book_.add(wall_load_entry(wall_slots_[i][s]));
  stats_.wall_contacts = wall_book_.contacts();
}

}  // namespace pdrig::sim::dem
