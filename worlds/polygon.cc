#include "worlds/polygon.h"

#include <algorithm>
#include <cmath>

namespace monofrontier::worlds {
namespace {

// Inside triangle abc (counter-clockwise) or on its boundary: a vertex on an
// edge of a candidate ear (a reflex vertex touching the diagonal) must block
// it, or the ear would cover area outside the polygon.
bool InTriangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                const Eigen::Vector2d& c) {
  constexpr double kEps = 1e-12;
  return Cross(b - a, p - a) >= -kEps && Cross(c - b, p - b) >= -kEps &&
         Cross(a - c, p - c) >= -kEps;
}


}  // namespace

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// ---------------------------------------------------------------------------
// Polygons.

double SignedArea(const std::vector<Eigen::Vector2d>& polygon) {
  double area = 0.0;
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) area += Cross(polygon[i], polygon[(i + 1) % n]);
  return 0.5 * area;
}

bool PointInPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  bool inside = false;
  const size_t n = polygon.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

std::vector<std::array<int, 3>> TriangulatePolygon(const std::vector<Eigen::Vector2d>& polygon) {
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> ring(polygon.size());
  for (size_t i = 0; i < polygon.size(); ++i) ring[i] = static_cast<int>(i);
  if (SignedArea(polygon) < 0) std::reverse(ring.begin(), ring.end());
  constexpr double kCollinear = 1e-14;
  while (ring.size() >= 3) {
    const size_t n = ring.size();
    bool clipped = false;
    for (size_t k = 0; k < n && !clipped; ++k) {
      const int ia = ring[(k + n - 1) % n], ib = ring[k], ic = ring[(k + 1) % n];
      const Eigen::Vector2d &a = polygon[ia], &b = polygon[ib], &c = polygon[ic];
      const double turn = Cross(b - a, c - b);
      if (std::abs(turn) <= kCollinear) {  // collinear or repeated: drop it
        ring.erase(ring.begin() + static_cast<long>(k));
        clipped = true;
        break;
      }
      if (turn < 0) continue;  // reflex
      bool ear = true;
      for (size_t m = 0; m < n && ear; ++m) {
        const int ip = ring[m];
        if (ip == ia || ip == ib || ip == ic) continue;
        const Eigen::Vector2d& p = polygon[ip];
        if (p == a || p == b || p == c) continue;
        if (InTriangle(p, a, b, c)) ear = false;
      }
      if (!ear) continue;
      if (n > 3 || turn > kCollinear) triangles.push_back({ia, ib, ic});
      ring.erase(ring.begin() + static_cast<long>(k));
      clipped = true;
    }
    if (!clipped) break;  // not a simple polygon; give up on the rest
    if (ring.size() < 3) break;
  }
  return triangles;
}

namespace {

std::vector<Eigen::Vector2d> ClipHalfPlane(const std::vector<Eigen::Vector2d>& polygon,
                                           const Eigen::Vector2d& origin,
                                           const Eigen::Vector2d& axis, double limit) {
  std::vector<Eigen::Vector2d> out;
  const size_t n = polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    const double da = (a - origin).dot(axis) - limit;
    const double db = (b - origin).dot(axis) - limit;
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector2d> ClipPolygonToSlab(const std::vector<Eigen::Vector2d>& polygon,
                                               const Eigen::Vector2d& origin,
                                               const Eigen::Vector2d& axis, double lo, double hi) {
  std::vector<Eigen::Vector2d> out = polygon;
  if (std::isfinite(lo)) out = ClipHalfPlane(out, origin, axis, lo);
  if (std::isfinite(hi)) out = ClipHalfPlane(out, origin, -axis, -hi);
  return out;
}

}  // namespace monofrontier::worlds
