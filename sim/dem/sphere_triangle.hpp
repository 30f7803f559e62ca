#pragma once
// Closest point on a triangle to a point, with the Voronoi region it falls in (face, one
// of three edges, one of three vertices). Ericson, Real-Time Collision Detection (2005)
// sec. 5.1.5; exact up to round-off.
#include "sim/dem/vec3.hpp"

namespace pdrig::sim::dem {

enum class TriangleRegion : unsigned char { face = 0, edge = 1, vertex = 2 };

struct ClosestPoint {
  Vec3 point;
  TriangleRegion region;
  int feature;  // edge k = (v_k, v_{k+1 mod 3}); vertex k; -1 for the face
};

ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace pdrig::sim::dem
