#pragma once

// Plan polygons (world frame, metres): area, containment, triangulation and
// clipping, for the scene mesh, the plan image, footprints and the oracle.

#include <array>
#include <vector>

#include <Eigen/Core>

namespace monofrontier::worlds {

// z of the cross product a × b.
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b);

// Signed area of a polygon, positive when counter-clockwise.
double SignedArea(const std::vector<Eigen::Vector2d>& polygon);
// Even-odd point-in-polygon test (either orientation).
bool PointInPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon);
// Ear-clipping triangulation of a simple polygon (convex or concave, either
// orientation). Triangles index `polygon` and are counter-clockwise seen from
// +z. Degenerate (collinear) input yields fewer triangles, never a crash.
std::vector<std::array<int, 3>> TriangulatePolygon(const std::vector<Eigen::Vector2d>& polygon);

// The part of `polygon` (convex) where lo <= (p - origin).dot(axis) <= hi;
// lo and hi may be infinite (Sutherland-Hodgman).
std::vector<Eigen::Vector2d> ClipPolygonToSlab(const std::vector<Eigen::Vector2d>& polygon,
                                               const Eigen::Vector2d& origin,
                                               const Eigen::Vector2d& axis, double lo, double hi);

}  // namespace monofrontier::worlds
