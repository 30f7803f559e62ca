#include "sim/coupling/frozen_bed.hpp"

#include <cmath>
#include <limits>

namespace pdrig::sim::coupling {

namespace {

using dem::Vec3;

// Distance along the ray o + s d (s > 0) to triangle (a, b, c), or infinity (Moller-Trumbore).
double ray_hit(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-30) return std::numeric_limits<double>::infinity();
  const Vec3 t = o - a;
  const double u = t.dot(p) / det;
  if (u < 0 || u > 1) return std::numeric_limits<double>::infinity();
  const Vec3 q = t.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return std::numeric_limits<double>::infinity();
  const double s = e2.dot(q) / det;
  return s > 0 ? s : std::numeric_limits<double>::infinity();
}

Vec3 turned(double theta, const Vec3& v) {  // R(-theta) v: an inertial vector seen in the frame
  const double c = std::cos(theta), s = std::sin(theta);
  return Vec3(c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z());
}

}  // namespace

FrozenBed::FrozenBed(const dem::Engine& eng) {
  const dem::FrameMotion& f = eng.frame();
  const double w = f.speed_rad_per_s;
  const double theta = f.prescribed ? f.angle_rad + w * (eng.time_s() - f.since_s) : w * eng.time_s();
  gravity_ = eng.options().gravity_m_per_s2;
  const dem::WallMesh& mesh = eng.walls();
  centroid_.resize(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tv = mesh.triangles[t];
    centroid_[t] = (mesh.vertices_m[tv[0]] + mesh.vertices_m[tv[1]] + mesh.vertices_m[tv[2]]) / 3.0;
  }
  const std::size_t n = eng.size();
  r_.resize(n);
  m_.resize(n);
  triangle_.assign(n, -1);
  lever_.assign(n, Vec3::Zero());
  const Vec3 g_frame = turned(theta, gravity_);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 r = eng.position(i) - f.axis_origin_m;
    const double m = eng.mass_kg(i), rad = eng.radius(i);
    r_[i] = r;
    m_[i] = m;
    mass_ += m;
    spin_inertia_ += 0.4 * m * rad * rad;
    axial_inertia_ += m * (r.x() * r.x() + r.y() * r.y()) + 0.4 * m * rad * rad;
    if (mesh.triangles.empty()) continue;
    // The carrier: the first wall along the particle's quasi-static load (gravity and the
    // centrifugal field); the nearest centroid if the ray meets none (a gap in the mesh).
    Vec3 d = g_frame + Vec3(w * w * r.x(), w * w * r.y(), 0.0);
    if (d.squaredNorm() == 0) d = Vec3(r.x(), r.y(), 0.0);
    const Vec3 o = eng.position(i);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tv = mesh.triangles[t];
      const double s = ray_hit(o, d, mesh.vertices_m[tv[0]], mesh.vertices_m[tv[1]], mesh.vertices_m[tv[2]]);
      if (s < best) {
        best = s;
        triangle_[i] = static_cast<int>(t);
      }
    }
    Vec3 hit = o + best * d;
    if (triangle_[i] < 0) {
      double near = std::numeric_limits<double>::infinity();
      for (std::size_t t = 0; t < centroid_.size(); ++t)
        if ((centroid_[t] - o).squaredNorm() < near) {
          near = (centroid_[t] - o).squaredNorm();
          triangle_[i] = static_cast<int>(t);
        }
      hit = centroid_[triangle_[i]];
    }
    lever_[i] = hit - centroid_[triangle_[i]];
  }
}

void FrozenBed::load(double theta, double w, double w_dot, const Vec3& a_o, bool per_triangle, dem::WallLoads& out) const {
  const Vec3 a0 = turned(theta, Vec3(gravity_ - a_o));
  if (per_triangle) {
    out.force_n.assign(centroid_.size(), Vec3::Zero());
    out.moment_nm.assign(centroid_.size(), Vec3::Zero());
  }
  Vec3 force = Vec3::Zero(), moment = Vec3::Zero();
  for (std::size_t i = 0; i < r_.size(); ++i) {
    const Vec3& r = r_[i];
    const Vec3 fi = m_[i] * (a0 + Vec3(w * w * r.x() + w_dot * r.y(), w * w * r.y() - w_dot * r.x(), 0.0));
    force += fi;
    moment += r.cross(fi);
    if (per_triangle && triangle_[i] >= 0) {
      out.force_n[triangle_[i]] += fi;
      out.moment_nm[triangle_[i]] += lever_[i].cross(fi);
    }
  }
  // The spins turn with the frame: the walls give each the torque I_i w', the bed gives back -I_i w'.
  moment.z() -= spin_inertia_ * w_dot;
  out.total_force_n = force;
  out.total_moment_nm = moment;
}

}  // namespace pdrig::sim::coupling
