#include "renderer/light_baking.h"

#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include <gtest/gtest.h>

namespace monofrontier::renderer {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using worlds::Light;
using worlds::Lighting;
using worlds::MeshBatch;
using worlds::MeshVertex;

constexpr double kExact = 1e-12;  // light factors computed in double

// Isotropic ambient keeps the expected values exact; the anisotropy has
// its own test.
Lighting AmbientOnly(double ambient) {
  Lighting lighting;
  lighting.ambient = ambient;
  lighting.ambient_anisotropy = 0.0;
  return lighting;
}

Light Directional(const Vector3d& direction, double intensity, const Vector3d& color) {
  Light l;
  l.type = Light::Type::kDirectional;
  l.direction = direction;
  l.intensity = intensity;
  l.color = color;
  return l;
}

Light Point(const Vector3d& position, double intensity, double range, const Vector3d& color) {
  Light l;
  l.type = Light::Type::kPoint;
  l.position = position;
  l.intensity = intensity;
  l.range = range;
  l.color = color;
  return l;
}

void ExpectNear(const Vector3d& got, const Vector3d& expected, double tol) {
  EXPECT_NEAR(got.x(), expected.x(), tol);
  EXPECT_NEAR(got.y(), expected.y(), tol);
  EXPECT_NEAR(got.z(), expected.z(), tol);
}

// -------------------------------------------------------------- DiffuseLight

TEST(DiffuseLight, AmbientOnly) {
  const Lighting lighting = AmbientOnly(0.35);
  EXPECT_EQ(DiffuseLight(lighting, Vector3d(1, 2, 3), Vector3d(0, 0, 1)),
            Vector3d::Constant(0.35));
  EXPECT_EQ(DiffuseLight(lighting, Vector3d(0, 0, 0), Vector3d(1, 0, 0)),
            Vector3d::Constant(0.35));
}

TEST(DiffuseLight, ZeroAmbientNoLightsIsBlack) {
  EXPECT_EQ(DiffuseLight(AmbientOnly(0.0), Vector3d(0, 0, 0), Vector3d(0, 0, 1)),
            Vector3d::Zero());
}

TEST(DiffuseLight, DirectionalStraightDownOnFloor) {
  Lighting lighting = AmbientOnly(0.2);
  const Vector3d color(1.0, 0.5, 0.25);
  lighting.lights.push_back(Directional(Vector3d(0, 0, -1), 0.7, color));
  ExpectNear(DiffuseLight(lighting, Vector3d(3, -1, 0), Vector3d(0, 0, 1)),
             Vector3d::Constant(0.2) + 0.7 * color, kExact);
}

TEST(DiffuseLight, DirectionalUnnormalisedDirection) {
  Lighting lighting = AmbientOnly(0.2);
  lighting.lights.push_back(Directional(Vector3d(0, 0, -5), 0.7, Vector3d::Ones()));
  ExpectNear(DiffuseLight(lighting, Vector3d(0, 0, 0), Vector3d(0, 0, 1)),
             Vector3d::Constant(0.9), kExact);
}

TEST(DiffuseLight, DirectionalStraightDownOnWallAddsNothing) {
  Lighting lighting = AmbientOnly(0.2);
  lighting.lights.push_back(Directional(Vector3d(0, 0, -1), 0.7, Vector3d::Ones()));
  for (const Vector3d& n : {Vector3d(1, 0, 0), Vector3d(0, -1, 0), Vector3d(0.6, 0.8, 0)}) {
    ExpectNear(DiffuseLight(lighting, Vector3d(0, 0, 1), n), Vector3d::Constant(0.2), kExact);
  }
}

TEST(DiffuseLight, DirectionalOnBackSideAddsNothing) {
  Lighting lighting = AmbientOnly(0.2);
  lighting.lights.push_back(Directional(Vector3d(0, 0, -1), 0.7, Vector3d::Ones()));
  // A ceiling (normal down) lit from above: only ambient.
  ExpectNear(DiffuseLight(lighting, Vector3d(0, 0, 2.5), Vector3d(0, 0, -1)),
             Vector3d::Constant(0.2), kExact);
}

TEST(DiffuseLight, PointLightTwoMetresAboveFloor) {
  Lighting lighting = AmbientOnly(0.2);
  const Vector3d color(1.0, 0.5, 0.25);
  const Vector3d p(0.7, -1.3, 0.0);
  lighting.lights.push_back(Point(p + Vector3d(0, 0, 2), 1.5, 10.0, color));
  // d = 2, range 10: (d/range)^4 = 0.0016, (1 - 0.0016)^2 = 0.99680256,
  // / max(d², 1) = / 4 -> 0.24920064, normal along the ray (cos = 1).
  const double attenuation = 0.24920064;
  ExpectNear(DiffuseLight(lighting, p, Vector3d(0, 0, 1)),
             Vector3d::Constant(0.2) + 1.5 * attenuation * color, kExact);
}

TEST(DiffuseLight, PointLightOblique) {
  Lighting lighting = AmbientOnly(0.0);
  const Vector3d p(0, 0, 0);
  lighting.lights.push_back(Point(Vector3d(2, 0, 2), 1.0, 4.0, Vector3d::Ones()));
  // d² = 8, (d/range)^4 = (8/16)^2 = 0.25, window² = 0.5625, / 8 = 0.0703125,
  // cos = 1/sqrt(2).
  const double expected = 0.0703125 / std::sqrt(2.0);
  ExpectNear(DiffuseLight(lighting, p, Vector3d(0, 0, 1)), Vector3d::Constant(expected), kExact);
}

TEST(DiffuseLight, PointLightCloserThanOneMetreIsClamped) {
  Lighting lighting = AmbientOnly(0.0);
  lighting.lights.push_back(Point(Vector3d(0, 0, 0.5), 1.0, 10.0, Vector3d::Ones()));
  // d = 0.5: the inverse square is clamped to 1; window (1 - 0.05^4)^2.
  const double w = 1.0 - std::pow(0.05, 4);
  ExpectNear(DiffuseLight(lighting, Vector3d::Zero(), Vector3d(0, 0, 1)),
             Vector3d::Constant(w * w), kExact);
}

TEST(DiffuseLight, PointLightAtOrBeyondRangeAddsNothing) {
  Lighting lighting = AmbientOnly(0.3);
  lighting.lights.push_back(Point(Vector3d(0, 0, 10.0), 5.0, 10.0, Vector3d::Ones()));  // at range
  lighting.lights.push_back(Point(Vector3d(0, 0, 10.5), 5.0, 10.0, Vector3d::Ones()));  // beyond
  lighting.lights.push_back(Point(Vector3d(30, 0, 1), 5.0, 10.0, Vector3d::Ones()));    // far
  EXPECT_EQ(DiffuseLight(lighting, Vector3d::Zero(), Vector3d(0, 0, 1)),
            Vector3d::Constant(0.3));  // exact: window clamps to 0
}

TEST(DiffuseLight, PointLightOnBackSideAddsNothing) {
  Lighting lighting = AmbientOnly(0.3);
  lighting.lights.push_back(Point(Vector3d(0, 0, 2), 5.0, 10.0, Vector3d::Ones()));
  EXPECT_EQ(DiffuseLight(lighting, Vector3d::Zero(), Vector3d(0, 0, -1)),
            Vector3d::Constant(0.3));
  // Grazing: the light in the surface's own plane adds nothing either.
  EXPECT_EQ(DiffuseLight(lighting, Vector3d(0, 0, 2) + Vector3d(1, 0, 0), Vector3d(0, 0, 1)),
            Vector3d::Constant(0.3));
}

TEST(DiffuseLight, PointLightAtTheSurfacePointIsFinite) {
  Lighting lighting = AmbientOnly(0.3);
  lighting.lights.push_back(Point(Vector3d(1, 1, 1), 5.0, 10.0, Vector3d::Ones()));
  const Vector3d light = DiffuseLight(lighting, Vector3d(1, 1, 1), Vector3d(0, 0, 1));
  EXPECT_TRUE(light.allFinite());
  EXPECT_EQ(light, Vector3d::Constant(0.3));  // zero vector to the light: no diffuse term
}

TEST(DiffuseLight, LightsAdd) {
  Lighting lighting = AmbientOnly(0.1);
  lighting.lights.push_back(Directional(Vector3d(0, 0, -1), 0.5, Vector3d(1, 0, 0)));
  lighting.lights.push_back(Directional(Vector3d(0, 0, -1), 0.25, Vector3d(0, 1, 0)));
  ExpectNear(DiffuseLight(lighting, Vector3d::Zero(), Vector3d(0, 0, 1)),
             Vector3d(0.6, 0.35, 0.1), kExact);
}

// -------------------------------------------------------- TessellateAndLight

MeshVertex MakeVertex(const Vector3d& p, const Vector3d& n, const Vector2d& uv) {
  MeshVertex v{};
  for (int k = 0; k < 3; ++k) {
    v.position[k] = static_cast<float>(p[k]);
    v.normal[k] = static_cast<float>(n[k]);
  }
  v.uv[0] = static_cast<float>(uv.x());
  v.uv[1] = static_cast<float>(uv.y());
  return v;
}

// A floor quad [x0, x0 + w] × [y0, y0 + h] at z = 0, normal up, uv = xy,
// as two counter-clockwise triangles sharing the diagonal (x0,y0)-(x1,y1).
MeshBatch FloorQuad(double x0, double y0, double w, double h) {
  MeshBatch batch;
  const Vector3d up(0, 0, 1);
  for (const Vector2d& c : {Vector2d(x0, y0), Vector2d(x0 + w, y0), Vector2d(x0 + w, y0 + h),
                            Vector2d(x0, y0 + h)}) {
    batch.vertices.push_back(MakeVertex(Vector3d(c.x(), c.y(), 0.0), up, c));
  }
  batch.indices = {0, 1, 2, 0, 2, 3};
  return batch;
}

MeshBatch OneTriangle(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  MeshBatch batch;
  const Vector3d n = (b - a).cross(c - a).normalized();
  batch.vertices = {MakeVertex(a, n, a.head<2>()), MakeVertex(b, n, b.head<2>()),
                    MakeVertex(c, n, c.head<2>())};
  batch.indices = {0, 1, 2};
  return batch;
}

Vector3d Position(const LitVertex& v) { return {v.position[0], v.position[1], v.position[2]}; }
Vector3d Normal(const LitVertex& v) { return {v.normal[0], v.normal[1], v.normal[2]}; }
Vector3d Front(const LitVertex& v) {
  return {v.light_front[0], v.light_front[1], v.light_front[2]};
}
Vector3d Back(const LitVertex& v) { return {v.light_back[0], v.light_back[1], v.light_back[2]}; }

// Signed area in the xy plane (positive: counter-clockwise seen from +z).
double SignedAreaXy(const LitVertex& a, const LitVertex& b, const LitVertex& c) {
  const Vector3d ab = Position(b) - Position(a), ac = Position(c) - Position(a);
  return 0.5 * (ab.x() * ac.y() - ab.y() * ac.x());
}

double Area(const LitVertex& a, const LitVertex& b, const LitVertex& c) {
  return 0.5 * (Position(b) - Position(a)).cross(Position(c) - Position(a)).norm();
}

Lighting TestLighting() {
  Lighting lighting = AmbientOnly(0.3);
  lighting.lights.push_back(Point(Vector3d(1.5, 1.2, 2.4), 2.0, 6.0, Vector3d(1, 0.9, 0.8)));
  lighting.lights.push_back(Directional(Vector3d(0.3, -0.2, -1), 0.4, Vector3d::Ones()));
  return lighting;
}

using FloatPoint = std::array<float, 3>;

// Output vertices within `tol` of the segment a-b, as exact float triples.
std::set<FloatPoint> VerticesOnSegment(const std::vector<LitVertex>& out, const Vector3d& a,
                                       const Vector3d& b, double tol) {
  std::set<FloatPoint> found;
  const Vector3d d = (b - a).normalized();
  for (const LitVertex& v : out) {
    const Vector3d p = Position(v);
    const double s = (p - a).dot(d);
    if (s < -tol || s > (b - a).norm() + tol) continue;
    if ((p - a - s * d).norm() < tol) found.insert({v.position[0], v.position[1], v.position[2]});
  }
  return found;
}

// Every triangle lies in one grid cell on every axis (eps: 1e-6 m).
void ExpectNoTriangleSpansAPlane(const std::vector<LitVertex>& out, double cell) {
  constexpr double eps = 1e-6;
  for (size_t t = 0; t + 2 < out.size(); t += 3) {
    for (int axis = 0; axis < 3; ++axis) {
      double lo = out[t].position[axis], hi = lo;
      for (size_t k = t; k < t + 3; ++k) {
        lo = std::min<double>(lo, out[k].position[axis]);
        hi = std::max<double>(hi, out[k].position[axis]);
      }
      EXPECT_EQ(std::floor(lo / cell), std::floor(std::max(lo, hi - eps) / cell))
          << "triangle " << t / 3 << " axis " << axis << " spans [" << lo << ", " << hi << "]";
    }
  }
}

TEST(TessellateAndLight, FloorQuadAreaIsPreserved) {
  const std::vector<LitVertex> out = TessellateAndLight(FloorQuad(0, 0, 4, 3), TestLighting(), 1.0);
  ASSERT_EQ(out.size() % 3, 0u);
  EXPECT_GT(out.size(), 12u * 3u);  // at least one triangle per cell
  double total = 0.0;
  for (size_t t = 0; t < out.size(); t += 3) {
    const double a = SignedAreaXy(out[t], out[t + 1], out[t + 2]);
    EXPECT_GE(a, 0.0) << "triangle " << t / 3 << " flipped";  // winding kept
    total += a;
  }
  // 1e-9 m²: vertex coordinates are floats, but the boundary points are
  // exact and interior points are shared, so the sum telescopes.
  EXPECT_NEAR(total, 12.0, 1e-9);
}

TEST(TessellateAndLight, FloorQuadStaysInsideAndInCells) {
  const std::vector<LitVertex> out = TessellateAndLight(FloorQuad(0, 0, 4, 3), TestLighting(), 1.0);
  ASSERT_FALSE(out.empty());
  for (const LitVertex& v : out) {
    // Inside the quad (exact bounds: cuts set the plane coordinate exactly,
    // the other one is an interpolation between in-range endpoints).
    EXPECT_GE(v.position[0], 0.0f);
    EXPECT_LE(v.position[0], 4.0f);
    EXPECT_GE(v.position[1], 0.0f);
    EXPECT_LE(v.position[1], 3.0f);
    EXPECT_EQ(v.position[2], 0.0f);
  }
  // The brief's check verbatim for cell = 1: floor(min) == floor(max - eps).
  for (size_t t = 0; t < out.size(); t += 3) {
    for (int axis = 0; axis < 2; ++axis) {
      const float lo = std::min({out[t].position[axis], out[t + 1].position[axis],
                                 out[t + 2].position[axis]});
      const float hi = std::max({out[t].position[axis], out[t + 1].position[axis],
                                 out[t + 2].position[axis]});
      EXPECT_EQ(std::floor(lo / 1.0), std::floor((hi - 1e-6) / 1.0))
          << "triangle " << t / 3 << " axis " << axis;
    }
  }
}

TEST(TessellateAndLight, NegativeCoordinatesQuad) {
  // Offset quad crossing the origin: planes at negative k too.
  const std::vector<LitVertex> out =
      TessellateAndLight(FloorQuad(-1.5, -0.75, 4.0, 3.0), TestLighting(), 0.5);
  double total = 0.0;
  for (size_t t = 0; t < out.size(); t += 3) total += SignedAreaXy(out[t], out[t + 1], out[t + 2]);
  EXPECT_NEAR(total, 12.0, 1e-9);  // m², as above (all corners exact in float)
  ExpectNoTriangleSpansAPlane(out, 0.5);
}

TEST(TessellateAndLight, CellLargerThanQuadReturnsInputTriangles) {
  const MeshBatch batch = FloorQuad(0.1, 0.2, 0.5, 0.4);
  const std::vector<LitVertex> out = TessellateAndLight(batch, TestLighting(), 1.0);
  ASSERT_EQ(out.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    const MeshVertex& in = batch.vertices[batch.indices[i]];
    for (int k = 0; k < 3; ++k) EXPECT_EQ(out[i].position[k], in.position[k]) << i;
  }
}

TEST(TessellateAndLight, SharedEdgeIsConforming) {
  const std::vector<LitVertex> out = TessellateAndLight(FloorQuad(0, 0, 4, 3), TestLighting(), 1.0);
  // Tessellate each triangle alone to know which one produced what.
  MeshBatch first = FloorQuad(0, 0, 4, 3), second = first;
  first.indices = {0, 1, 2};
  second.indices = {0, 2, 3};
  const auto on_a = VerticesOnSegment(TessellateAndLight(first, TestLighting(), 1.0),
                                      Vector3d(0, 0, 0), Vector3d(4, 3, 0), 1e-5);
  const auto on_b = VerticesOnSegment(TessellateAndLight(second, TestLighting(), 1.0),
                                      Vector3d(0, 0, 0), Vector3d(4, 3, 0), 1e-5);
  // Endpoints + x = 1, 2, 3 + y = 1, 2.
  EXPECT_EQ(on_a.size(), 7u);
  EXPECT_EQ(on_a, on_b);  // bit-identical float coordinates
}

TEST(TessellateAndLight, SharedEdgeIsConformingIn3d) {
  // Two triangles sharing a slanted edge that crosses x, y and z planes at
  // non-grid points; the second walks the edge the other way round.
  const Vector3d p(0.3, 0.1, 0.2), q(3.7, 2.9, 1.4);
  const Vector3d r(3.5, 0.2, 0.3), s(0.1, 2.6, 1.3);
  const auto on_a = VerticesOnSegment(TessellateAndLight(OneTriangle(p, q, r), TestLighting(), 1.0),
                                      p, q, 1e-5);
  const auto on_b = VerticesOnSegment(TessellateAndLight(OneTriangle(p, s, q), TestLighting(), 1.0),
                                      p, q, 1e-5);
  // Endpoints + x = 1, 2, 3 + y = 1, 2 + z = 1.
  EXPECT_EQ(on_a.size(), 8u);
  EXPECT_EQ(on_a, on_b);
}

TEST(TessellateAndLight, SlantedTrianglePreservesAreaAndCells) {
  const Vector3d p(0.3, 0.1, 0.2), q(3.7, 2.9, 1.4), r(3.5, 0.2, 0.3);
  const std::vector<LitVertex> out = TessellateAndLight(OneTriangle(p, q, r), TestLighting(), 0.5);
  double total = 0.0;
  for (size_t t = 0; t < out.size(); t += 3) total += Area(out[t], out[t + 1], out[t + 2]);
  // 1e-5 m²: pieces are not coplanar to float precision, so the sum does
  // not telescope exactly here.
  EXPECT_NEAR(total, 0.5 * (q - p).cross(r - p).norm(), 1e-5);
  ExpectNoTriangleSpansAPlane(out, 0.5);
}

TEST(TessellateAndLight, UvInterpolatedLinearly) {
  const std::vector<LitVertex> out = TessellateAndLight(FloorQuad(0, 0, 4, 3), TestLighting(), 1.0);
  ASSERT_FALSE(out.empty());
  for (const LitVertex& v : out) {
    // 1e-6: both are the same double interpolation rounded to float.
    EXPECT_NEAR(v.uv[0], v.position[0], 1e-6);
    EXPECT_NEAR(v.uv[1], v.position[1], 1e-6);
    EXPECT_NEAR((Normal(v) - Vector3d(0, 0, 1)).norm(), 0.0, 1e-7);
  }
}

TEST(TessellateAndLight, LightEqualsDiffuseLightAtVertex) {
  const Lighting lighting = TestLighting();
  const std::vector<LitVertex> out = TessellateAndLight(FloorQuad(0, 0, 4, 3), lighting, 1.0);
  ASSERT_FALSE(out.empty());
  for (const LitVertex& v : out) {
    // 1e-5: float storage of the vertex and of the light factors.
    ExpectNear(Front(v), DiffuseLight(lighting, Position(v), Normal(v)), 1e-5);
    ExpectNear(Back(v), DiffuseLight(lighting, Position(v), -Normal(v)), 1e-5);
  }
  // Lights are above the floor: its underside sees ambient only.
  ExpectNear(Back(out[0]), Vector3d::Constant(0.3), 1e-7);
}

TEST(TessellateAndLight, ZeroAreaTriangleGivesOnlyZeroAreaTriangles) {
  // Collinear along x across four cells. Split() keeps every piece with >= 3
  // vertices, so the cut produces zero-area slivers (some with coincident
  // points) rather than dropping the triangle; all stay on the segment.
  const Vector3d a(0, 0, 0), b(2, 0, 0), c(4, 0, 0);
  MeshBatch batch;
  for (const Vector3d& p : {a, b, c}) {
    batch.vertices.push_back(MakeVertex(p, Vector3d(0, 0, 1), p.head<2>()));
  }
  batch.indices = {0, 1, 2};
  const std::vector<LitVertex> out = TessellateAndLight(batch, TestLighting(), 1.0);
  ASSERT_EQ(out.size() % 3, 0u);
  EXPECT_FALSE(out.empty());
  for (size_t t = 0; t < out.size(); t += 3) {
    EXPECT_EQ(Area(out[t], out[t + 1], out[t + 2]), 0.0) << "triangle " << t / 3;  // exact
  }
  for (const LitVertex& v : out) {
    EXPECT_GE(v.position[0], 0.0f);
    EXPECT_LE(v.position[0], 4.0f);
    EXPECT_EQ(v.position[1], 0.0f);
    EXPECT_EQ(v.position[2], 0.0f);
    EXPECT_TRUE(Normal(v).allFinite());
    EXPECT_TRUE(Front(v).allFinite());
  }
  ExpectNoTriangleSpansAPlane(out, 1.0);
}

TEST(TessellateAndLight, PointTriangleIsReturnedUnchanged) {
  // All three vertices identical: no plane strictly inside, one triangle out.
  const Vector3d p(1.5, 2.5, 0.5);
  MeshBatch batch;
  for (int i = 0; i < 3; ++i) batch.vertices.push_back(MakeVertex(p, Vector3d(0, 0, 1), {0, 0}));
  batch.indices = {0, 1, 2};
  const std::vector<LitVertex> out = TessellateAndLight(batch, TestLighting(), 1.0);
  ASSERT_EQ(out.size(), 3u);
  for (const LitVertex& v : out) EXPECT_EQ(Position(v), p);
}

TEST(TessellateAndLight, SmallTriangleInsideOneCellIsUnchanged) {
  const Vector3d a(1.1, 2.2, 0.3), b(1.8, 2.3, 0.4), c(1.4, 2.9, 0.35);
  const MeshBatch batch = OneTriangle(a, b, c);
  const Lighting lighting = TestLighting();
  const std::vector<LitVertex> out = TessellateAndLight(batch, lighting, 1.0);
  ASSERT_EQ(out.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const MeshVertex& in = batch.vertices[i];
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(out[i].position[k], in.position[k]);  // bit-identical, same order
      EXPECT_EQ(out[i].normal[k], in.normal[k]);
    }
    EXPECT_EQ(out[i].uv[0], in.uv[0]);
    EXPECT_EQ(out[i].uv[1], in.uv[1]);
    ExpectNear(Front(out[i]), DiffuseLight(lighting, Position(out[i]), Normal(out[i])), 1e-5);
  }
}

TEST(TessellateAndLight, TriangleTouchingAPlaneIsUnchanged) {
  // One vertex exactly on x = 1 and the rest inside cell [1, 2]: not cut.
  const std::vector<LitVertex> out = TessellateAndLight(
      OneTriangle(Vector3d(1, 0.2, 0), Vector3d(1.5, 0.2, 0), Vector3d(1.2, 0.7, 0)),
      TestLighting(), 1.0);
  EXPECT_EQ(out.size(), 3u);
}

TEST(TessellateAndLight, EmptyBatchAndDanglingIndices) {
  EXPECT_TRUE(TessellateAndLight(MeshBatch(), TestLighting(), 1.0).empty());
  // Indices not a multiple of 3: the incomplete trailing triangle is ignored.
  MeshBatch batch = FloorQuad(0.1, 0.1, 0.5, 0.5);
  batch.indices = {0, 1, 2, 0, 2};
  EXPECT_EQ(TessellateAndLight(batch, TestLighting(), 1.0).size(), 3u);
}

}  // namespace
}  // namespace monofrontier::renderer

namespace monofrontier::renderer {
namespace {

TEST(DiffuseLight, AnisotropicAmbientSeparatesCornerFaces) {
  worlds::Lighting lighting;
  lighting.ambient = 0.4;
  lighting.ambient_anisotropy = 0.25;
  lighting.ambient_direction = Eigen::Vector3d(0.6, 0.8, 0.0);
  // 0.4 * (1 + 0.25 * n.a): faces +x and -y of a corner differ by 0.07.
  EXPECT_NEAR(DiffuseLight(lighting, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0)).x(),
              0.4 * (1 + 0.25 * 0.6), 1e-12);
  EXPECT_NEAR(DiffuseLight(lighting, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -1, 0)).x(),
              0.4 * (1 - 0.25 * 0.8), 1e-12);
  // A floor (normal up, perpendicular to the direction) sees the plain ambient.
  EXPECT_NEAR(DiffuseLight(lighting, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 1)).x(), 0.4,
              1e-12);
}

}  // namespace
}  // namespace monofrontier::renderer
