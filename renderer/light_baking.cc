#include "renderer/light_baking.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace monofrontier::renderer {
namespace {

struct Vertex {
  Eigen::Vector3d position;
  Eigen::Vector3d normal;
  Eigen::Vector2d uv;
};

bool LexLess(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
}

// The point where edge a-b crosses plane position[axis] = c, computed from
// the endpoints in lexicographic order so both triangles sharing the edge
// get the same bits.
Vertex Intersect(const Vertex& a_in, const Vertex& b_in, int axis, double c) {
  const bool swap = LexLess(b_in.position, a_in.position);
  const Vertex& a = swap ? b_in : a_in;
  const Vertex& b = swap ? a_in : b_in;
  const double t = (c - a.position[axis]) / (b.position[axis] - a.position[axis]);
  Vertex v;
  v.position = a.position + t * (b.position - a.position);
  v.position[axis] = c;
  v.normal = (a.normal + t * (b.normal - a.normal)).normalized();
  v.uv = a.uv + t * (b.uv - a.uv);
  return v;
}

// Splits convex polygon `poly` by the plane position[axis] = c into the part
// below and the part above (either may come out empty). Vertices on the
// plane go to both sides.
void Split(const std::vector<Vertex>& poly, int axis, double c, std::vector<Vertex>* below,
           std::vector<Vertex>* above) {
  below->clear();
  above->clear();
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const Vertex& p = poly[i];
    const Vertex& q = poly[(i + 1) % n];
    const double dp = p.position[axis] - c, dq = q.position[axis] - c;
    if (dp <= 0) below->push_back(p);
    if (dp >= 0) above->push_back(p);
    if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0)) {
      const Vertex x = Intersect(p, q, axis, c);
      below->push_back(x);
      above->push_back(x);
    }
  }
  if (below->size() < 3) below->clear();
  if (above->size() < 3) above->clear();
}

Vertex FromMesh(const worlds::MeshVertex& m) {
  Vertex v;
  v.position = Eigen::Vector3d(m.position[0], m.position[1], m.position[2]);
  v.normal = Eigen::Vector3d(m.normal[0], m.normal[1], m.normal[2]);
  v.uv = Eigen::Vector2d(m.uv[0], m.uv[1]);
  return v;
}

LitVertex Lit(const Vertex& v, const worlds::Lighting& lighting) {
  LitVertex out{};
  const Eigen::Vector3d front = DiffuseLight(lighting, v.position, v.normal);
  const Eigen::Vector3d back = DiffuseLight(lighting, v.position, -v.normal);
  for (int k = 0; k < 3; ++k) {
    out.position[k] = static_cast<float>(v.position[k]);
    out.normal[k] = static_cast<float>(v.normal[k]);
    out.light_front[k] = static_cast<float>(front[k]);
    out.light_back[k] = static_cast<float>(back[k]);
  }
  out.uv[0] = static_cast<float>(v.uv.x());
  out.uv[1] = static_cast<float>(v.uv.y());
  return out;
}

}  // namespace

double PointLightFalloff(const worlds::Light& light, double d2) {
  const double r2 = d2 / (light.range * light.range);
  const double window = std::clamp(1.0 - r2 * r2, 0.0, 1.0);
  return window * window / std::max(d2, 1.0);
}

Eigen::Vector3d DiffuseLight(const worlds::Lighting& lighting, const Eigen::Vector3d& point,
                             const Eigen::Vector3d& normal) {
  Eigen::Vector3d light = Eigen::Vector3d::Constant(
      lighting.ambient *
      (1.0 + lighting.ambient_anisotropy * normal.dot(lighting.ambient_direction.normalized())));
  for (const worlds::Light& l : lighting.lights) {
    const Eigen::Vector3d radiance = l.color * l.intensity;
    if (l.type == worlds::Light::Type::kDirectional) {
      const Eigen::Vector3d to_light = -l.direction.normalized();
      light += radiance * std::max(normal.dot(to_light), 0.0);
      continue;
    }
    const Eigen::Vector3d to_light = l.position - point;
    const double d2 = std::max(to_light.squaredNorm(), 1e-12);
    const double attenuation = PointLightFalloff(l, d2);
    light += radiance * (attenuation * std::max(normal.dot(to_light) / std::sqrt(d2), 0.0));
  }
  return light;
}

double TessellatedTrianglesEstimate(const worlds::MeshBatch& batch, double cell_m) {
  double total = 0.0;
  for (size_t t = 0; t + 2 < batch.indices.size(); t += 3) {
    double n[3];
    for (int axis = 0; axis < 3; ++axis) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (size_t k = 0; k < 3; ++k) {
        const size_t index = batch.indices[t + k];
        if (index >= batch.vertices.size()) return total;  // TessellateAndLight's precondition
        const double p = batch.vertices[index].position[axis];
        lo = std::min(lo, p);
        hi = std::max(hi, p);
      }
      // Grid planes strictly inside (lo, hi), plus one.
      n[axis] = std::floor(hi / cell_m) - std::floor(lo / cell_m) + 1.0;
      if (!std::isfinite(n[axis])) return std::numeric_limits<double>::infinity();
    }
    // A plane meets about as many cells as its three axis projections
    // cover; each cell's piece is fanned into a few triangles.
    total += 2.0 * (n[0] * n[1] + n[1] * n[2] + n[0] * n[2]);
  }
  return total;
}

std::vector<LitVertex> TessellateAndLight(const worlds::MeshBatch& batch,
                                          const worlds::Lighting& lighting, double cell_m) {
  std::vector<LitVertex> out;
  std::vector<std::vector<Vertex>> pieces, next;
  std::vector<Vertex> below, above;
  for (size_t t = 0; t + 2 < batch.indices.size(); t += 3) {
    pieces.assign(1, {FromMesh(batch.vertices[batch.indices[t]]),
                      FromMesh(batch.vertices[batch.indices[t + 1]]),
                      FromMesh(batch.vertices[batch.indices[t + 2]])});
    for (int axis = 0; axis < 3; ++axis) {
      next.clear();
      for (std::vector<Vertex>& piece : pieces) {
        double lo = piece[0].position[axis], hi = lo;
        for (const Vertex& v : piece) {
          lo = std::min(lo, v.position[axis]);
          hi = std::max(hi, v.position[axis]);
        }
        // Planes strictly inside (lo, hi), in ascending order.
        for (double k = std::floor(lo / cell_m) + 1; k * cell_m < hi; k += 1.0) {
          const double c = k * cell_m;
          if (c <= lo) continue;
          Split(piece, axis, c, &below, &above);
          if (!below.empty()) next.push_back(below);
          if (above.empty()) {
            piece.clear();
            break;
          }
          piece = above;
        }
        if (piece.size() >= 3) next.push_back(piece);
      }
      pieces.swap(next);
    }
    // Fan-triangulate each convex piece (no new vertices on its edges).
    for (const std::vector<Vertex>& piece : pieces) {
      const LitVertex first = Lit(piece[0], lighting);
      LitVertex prev = Lit(piece[1], lighting);
      for (size_t i = 2; i < piece.size(); ++i) {
        const LitVertex cur = Lit(piece[i], lighting);
        out.push_back(first);
        out.push_back(prev);
        out.push_back(cur);
        prev = cur;
      }
    }
  }
  return out;
}

}  // namespace monofrontier::renderer
