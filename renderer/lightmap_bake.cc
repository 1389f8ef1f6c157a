#include "renderer/lightmap_bake.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <thread>
#include <tuple>

#include <embree3/rtcore.h>

#include "core/parallel.h"
#include "renderer/light_baking.h"

namespace monofrontier::renderer {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
// Ray origins stand this far off the surface (metres): above float noise at
// building scale, below every thickness the worlds use (casings stand 1 cm
// out of a wall).
constexpr double kRayOffset = 1e-3;
// A texel whose gather rays hit back faces this often lies inside other
// geometry (a floor texel under a wall, a wall end inside its neighbour).
constexpr double kInsideBackFraction = 0.25;
// Texel size of window backdrops, in texels of the rest.
constexpr double kBackdropTexelScale = 10.0;
// Largest atlas side (llvmpipe's GL_MAX_TEXTURE_SIZE is 16384).
constexpr int kMaxAtlasSide = 16384;
constexpr int kMaxLightSamples = 256;  // BakeSettings::light_samples' bound
// A glossy material's albedo channel below this reflects nothing baked.
constexpr double kMinReflectAlbedo = 1e-3;
// Indirect light is averaged over (2 r + 1)^2 valid texels (r = this).
constexpr int kIndirectSmoothRadius = 2;

struct Chart {
  int batch = 0;
  std::vector<int> triangles;  // triangle indices t (indices[3t..3t+2])
  Vector3d normal, u_axis, v_axis;
  double offset = 0;           // plane: normal . p = offset
  double texel = 0;            // metres per texel side
  double u0 = 0, v0 = 0;       // plane coordinates of texel (0, 0)'s corner
  int w = 0, h = 0;            // texels
  int x = 0, y = 0;            // atlas position
};

Vector3d Position(const worlds::MeshBatch& b, uint32_t index) {
  const float* p = b.vertices[index].position;
  return {p[0], p[1], p[2]};
}
Vector3d Normal(const worlds::MeshBatch& b, uint32_t index) {
  const float* n = b.vertices[index].normal;
  return {n[0], n[1], n[2]};
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void Join(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // smallest index is the root
  }
};

// Charts of one batch: coplanar triangles connected through shared corner
// positions, in order of their first triangle.
void ChartBatch(const worlds::MeshBatch& b, int batch, double texel, std::vector<Chart>* out) {
  // Window backdrops are large (they fill every view through the opening)
  // and seen only through it: a tenth of the resolution.
  if (b.class_id == worlds::ClassId::kWindow) texel *= kBackdropTexelScale;
  const size_t n = b.indices.size() / 3;
  if (n == 0) return;
  std::vector<Vector3d> normals(n);
  std::vector<double> offsets(n);
  using PlaneKey = std::tuple<long, long, long, long>;
  std::map<PlaneKey, std::vector<int>> planes;  // ordered: deterministic
  for (size_t t = 0; t < n; ++t) {
    const Vector3d p0 = Position(b, b.indices[3 * t]), p1 = Position(b, b.indices[3 * t + 1]),
                   p2 = Position(b, b.indices[3 * t + 2]);
    Vector3d g = (p1 - p0).cross(p2 - p0);
    const Vector3d vn = Normal(b, b.indices[3 * t]) + Normal(b, b.indices[3 * t + 1]) +
                        Normal(b, b.indices[3 * t + 2]);
    if (g.norm() < 1e-12) {
      g = vn.norm() > 1e-12 ? vn : Vector3d(0, 0, 1);
    } else if (g.dot(vn) < 0) {
      g = -g;
    }
    normals[t] = g.normalized();
    offsets[t] = normals[t].dot(p0);
    const PlaneKey key{std::lround(normals[t].x() * 1000), std::lround(normals[t].y() * 1000),
                       std::lround(normals[t].z() * 1000), std::lround(offsets[t] * 10000)};
    planes[key].push_back(static_cast<int>(t));
  }
  UnionFind uf(n);
  for (const auto& [key, triangles] : planes) {
    std::map<std::tuple<long, long, long>, int> corner_owner;
    for (const int t : triangles) {
      for (int k = 0; k < 3; ++k) {
        const Vector3d p = Position(b, b.indices[3 * t + k]);
        const std::tuple<long, long, long> q{std::lround(p.x() * 1e5), std::lround(p.y() * 1e5),
                                             std::lround(p.z() * 1e5)};
        auto [it, inserted] = corner_owner.emplace(q, t);
        if (!inserted) uf.Join(t, it->second);
      }
    }
  }
  std::map<int, size_t> chart_of_root;
  for (size_t t = 0; t < n; ++t) {
    const int root = uf.Find(static_cast<int>(t));
    auto it = chart_of_root.find(root);
    if (it == chart_of_root.end()) {
      it = chart_of_root.emplace(root, out->size()).first;
      Chart chart;
      chart.batch = batch;
      chart.texel = texel;
      chart.normal = normals[root];
      chart.offset = offsets[root];
      const Vector3d& nn = chart.normal;
      chart.u_axis = std::abs(nn.z()) > 0.7 ? Vector3d(1, 0, 0) - nn.x() * nn
                                             : Vector3d(0, 0, 1).cross(nn);
      chart.u_axis.normalize();
      chart.v_axis = nn.cross(chart.u_axis);
      out->push_back(chart);
    }
    (*out)[it->second].triangles.push_back(static_cast<int>(t));
  }
  // Texel grids.
  for (auto& [root, index] : chart_of_root) {
    Chart& c = (*out)[index];
    double umin = std::numeric_limits<double>::infinity(), umax = -umin, vmin = umin, vmax = -umin;
    for (const int t : c.triangles) {
      for (int k = 0; k < 3; ++k) {
        const Vector3d p = Position(b, b.indices[3 * t + k]);
        umin = std::min(umin, p.dot(c.u_axis));
        umax = std::max(umax, p.dot(c.u_axis));
        vmin = std::min(vmin, p.dot(c.v_axis));
        vmax = std::max(vmax, p.dot(c.v_axis));
      }
    }
    c.u0 = umin - texel;
    c.v0 = vmin - texel;
    c.w = static_cast<int>(std::ceil((umax - umin) / texel - 1e-9)) + 2;
    c.h = static_cast<int>(std::ceil((vmax - vmin) / texel - 1e-9)) + 2;
  }
}

struct Atlas {
  std::vector<Chart> charts;
  int width = 0, height = 0;
};

Result<Atlas> Layout(const worlds::SceneMesh& mesh, const BakeSettings& settings) {
  Atlas atlas;
  const double texel = settings.texel_m;
  // The largest chart extent first, so an absurd world fails before charting
  // all of it.
  for (size_t b = 0; b < mesh.batches.size(); ++b) {
    ChartBatch(mesh.batches[b], static_cast<int>(b), texel, &atlas.charts);
  }
  double area = 0;
  int max_w = 1;
  for (const Chart& c : atlas.charts) {
    area += static_cast<double>(c.w) * c.h;
    max_w = std::max(max_w, c.w);
    if (c.w > kMaxAtlasSide || c.h > kMaxAtlasSide || !(area <= settings.max_texels)) {
      return Error{"lightmap: more than " + std::to_string(settings.max_texels) +
                   " texels (or a side over " + std::to_string(kMaxAtlasSide) + ") at " +
                   FormatOptionValue(texel) +
                   " m per texel: raise bake.texel_m or make the world smaller"};
    }
  }
  // Shelf packing, tallest charts first (ties by index: deterministic).
  std::vector<size_t> order(atlas.charts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return std::make_pair(atlas.charts[a].h, atlas.charts[a].w) >
           std::make_pair(atlas.charts[b].h, atlas.charts[b].w);
  });
  atlas.width = std::min(kMaxAtlasSide, std::max(max_w, static_cast<int>(std::ceil(std::sqrt(area)))));
  int x = 0, y = 0, shelf = 0;
  for (const size_t i : order) {
    Chart& c = atlas.charts[i];
    if (x + c.w > atlas.width) {
      x = 0;
      y += shelf;
      shelf = 0;
    }
    c.x = x;
    c.y = y;
    x += c.w;
    shelf = std::max(shelf, c.h);
  }
  atlas.height = std::max(1, y + shelf);
  if (atlas.height > kMaxAtlasSide ||
      static_cast<double>(atlas.width) * atlas.height > settings.max_texels) {
    return Error{"lightmap: the atlas needs " + std::to_string(atlas.width) + " x " +
                 std::to_string(atlas.height) + " texels, more than bake.max_texels (" +
                 std::to_string(settings.max_texels) + ") or a side over " +
                 std::to_string(kMaxAtlasSide) + ": raise bake.texel_m"};
  }
  return atlas;
}

LightmapLayout CornerUvs(const worlds::SceneMesh& mesh, const Atlas& atlas) {
  LightmapLayout layout;
  layout.width = atlas.width;
  layout.height = atlas.height;
  layout.corner_uv.resize(mesh.batches.size());
  for (size_t b = 0; b < mesh.batches.size(); ++b) {
    layout.corner_uv[b].assign(mesh.batches[b].indices.size() / 3 * 6, 0.0f);
  }
  for (const Chart& c : atlas.charts) {
    const worlds::MeshBatch& b = mesh.batches[c.batch];
    std::vector<float>& uv = layout.corner_uv[c.batch];
    for (const int t : c.triangles) {
      for (int k = 0; k < 3; ++k) {
        const Vector3d p = Position(b, b.indices[3 * t + k]);
        const double x = c.x + (p.dot(c.u_axis) - c.u0) / c.texel;
        const double y = c.y + (p.dot(c.v_axis) - c.v0) / c.texel;
        uv[6 * t + 2 * k] = static_cast<float>(x / atlas.width);
        uv[6 * t + 2 * k + 1] = static_cast<float>(y / atlas.height);
      }
    }
  }
  return layout;
}

// ---- sampling --------------------------------------------------------------

// splitmix64: one independent stream per texel.
struct Random {
  uint64_t state;
  uint64_t Next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) / 9007199254740992.0; }
};

double RadicalInverse2(uint32_t bits) {
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return static_cast<double>(bits) * 2.3283064365386963e-10;
}

// The Hammersley set of n points with its first coordinate as an angle:
// point k of the set shifted by (r1, r2) has angle 2 pi ((k + 0.5) / n + r1)
// and second coordinate (RadicalInverse2(k) + r2) mod 1. The angles' cosines
// and sines come from the unshifted set's by one rotation per shift, not a
// sincos per point.
class AngleSet {
 public:
  explicit AngleSet(int n) : cos_(n), sin_(n), radical_(n) {
    for (int k = 0; k < n; ++k) {
      const double a = 2 * kPi * (k + 0.5) / n;
      cos_[k] = std::cos(a);
      sin_[k] = std::sin(a);
      radical_[k] = RadicalInverse2(static_cast<uint32_t>(k));
    }
  }
  struct Shift {
    double c, s, r2;
  };
  static Shift MakeShift(double r1, double r2) {
    return {std::cos(2 * kPi * r1), std::sin(2 * kPi * r1), r2};
  }
  // cos and sin of point k's angle, and its second coordinate.
  void Point(int k, const Shift& shift, double* cosine, double* sine, double* v) const {
    *cosine = cos_[k] * shift.c - sin_[k] * shift.s;
    *sine = sin_[k] * shift.c + cos_[k] * shift.s;
    const double b = radical_[k] + shift.r2;
    *v = b - std::floor(b);
  }

 private:
  std::vector<double> cos_, sin_, radical_;
};

void Basis(const Vector3d& n, Vector3d* t, Vector3d* b) {
  *t = (std::abs(n.x()) > 0.5 ? Vector3d(0, 1, 0) : Vector3d(1, 0, 0)).cross(n).normalized();
  *b = n.cross(*t);
}

// Closest point of triangle abc to p (2-D), and the squared distance.
Vector2d ClosestOnTriangle(const Vector2d& p, const Vector2d& a, const Vector2d& b,
                           const Vector2d& c) {
  const auto cross = [](const Vector2d& u, const Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
  const double area = cross(b - a, c - a);
  if (std::abs(area) > 1e-18) {
    const double s = area > 0 ? 1.0 : -1.0;
    if (s * cross(b - a, p - a) >= 0 && s * cross(c - b, p - b) >= 0 &&
        s * cross(a - c, p - c) >= 0) {
      return p;
    }
  }
  Vector2d best = a;
  double best_d2 = std::numeric_limits<double>::infinity();
  const Vector2d corners[3] = {a, b, c};
  for (int e = 0; e < 3; ++e) {
    const Vector2d& u = corners[e];
    const Vector2d& v = corners[(e + 1) % 3];
    const Vector2d d = v - u;
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - u).dot(d) / len2, 0.0, 1.0) : 0.0;
    const Vector2d q = u + t * d;
    const double d2 = (q - p).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  return best;
}

enum TexelState : uint8_t { kUnused = 0, kValid = 1, kInside = 2 };

struct TexelSample {
  Vector3d p = Vector3d::Zero();
  Vector3d n = Vector3d::UnitZ();
};

struct Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<int> batch_of_geometry;
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

Status BuildScene(const worlds::SceneMesh& mesh, Embree* e) {
  // One build thread: the BVH, and so every tie between equal hits, is the
  // same whatever the machine.
  e->device = rtcNewDevice("threads=1,set_affinity=0");
  if (e->device == nullptr) {
    return Error{"lightmap: Embree device creation failed (error " +
                 std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")"};
  }
  e->scene = rtcNewScene(e->device);
  rtcSetSceneBuildQuality(e->scene, RTC_BUILD_QUALITY_HIGH);
  for (size_t bi = 0; bi < mesh.batches.size(); ++bi) {
    const worlds::MeshBatch& b = mesh.batches[bi];
    if (b.light >= 0 || b.indices.size() < 3) continue;  // fixtures: the light stands for them
    RTCGeometry g = rtcNewGeometry(e->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), b.vertices.size()));
    auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), b.indices.size() / 3));
    if (v == nullptr || ix == nullptr) {
      rtcReleaseGeometry(g);
      return Error{"lightmap: Embree could not allocate the geometry of batch " +
                   std::to_string(bi)};
    }
    for (size_t k = 0; k < b.vertices.size(); ++k) {
      for (int a = 0; a < 3; ++a) v[3 * k + a] = b.vertices[k].position[a];
    }
    for (size_t k = 0; k + 2 < b.indices.size(); k += 3) {
      for (int a = 0; a < 3; ++a) ix[k + a] = b.indices[k + a];
    }
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(e->scene, g);
    rtcReleaseGeometry(g);
    if (id >= e->batch_of_geometry.size()) e->batch_of_geometry.resize(id + 1, -1);
    e->batch_of_geometry[id] = static_cast<int>(bi);
  }
  rtcCommitScene(e->scene);
  const RTCError error = rtcGetDeviceError(e->device);
  if (error != RTC_ERROR_NONE) {
    return Error{"lightmap: Embree scene build failed (error " +
                 std::to_string(static_cast<int>(error)) + ")"};
  }
  return Status::Ok();
}

bool Occluded(RTCScene scene, const Vector3d& org, const Vector3d& dir, double tfar) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray{};
  ray.org_x = static_cast<float>(org.x());
  ray.org_y = static_cast<float>(org.y());
  ray.org_z = static_cast<float>(org.z());
  ray.dir_x = static_cast<float>(dir.x());
  ray.dir_y = static_cast<float>(dir.y());
  ray.dir_z = static_cast<float>(dir.z());
  ray.tnear = 0.0f;
  ray.tfar = static_cast<float>(tfar);
  ray.mask = 0xFFFFFFFFu;
  ray.flags = 0;
  rtcOccluded1(scene, &context, &ray);
  return ray.tfar < 0.0f;
}

class Baker {
 public:
  Baker(const worlds::World& world, const worlds::SceneMesh& mesh, const BakeSettings& settings,
        Atlas atlas)
      : world_(world),
        mesh_(mesh),
        settings_(settings),
        atlas_(std::move(atlas)),
        light_set_(settings.light_samples),
        gather_set_(settings.gather_samples) {}

  Status Run(Lightmap* out) {
    MF_RETURN_IF_ERROR(BuildScene(mesh_, &embree_));
    const size_t texels = static_cast<size_t>(atlas_.width) * atlas_.height;
    state_.assign(texels, kUnused);
    samples_.assign(texels, TexelSample{});
    direct_.assign(texels, Vector3d::Zero());
    indirect_.assign(texels, Vector3d::Zero());
    chart_of_triangle_.resize(mesh_.batches.size());
    for (size_t b = 0; b < mesh_.batches.size(); ++b) {
      chart_of_triangle_[b].assign(mesh_.batches[b].indices.size() / 3, -1);
      const worlds::Material& m = world_.MaterialOrDefault(mesh_.batches[b].material);
      albedo_.push_back(MeanAlbedo(m).cwiseProduct(mesh_.batches[b].base_color.cast<double>()));
      emission_.push_back(m.emission + mesh_.batches[b].emission.cast<double>());
      // Glossy materials reflect their surroundings too (below, Finish).
      Vector3d reflect = Vector3d::Zero();
      if (m.specular > 0) {
        for (int a = 0; a < 3; ++a) {
          if (albedo_.back()[a] > kMinReflectAlbedo) reflect[a] = m.specular / albedo_.back()[a];
        }
      }
      reflect_.push_back(reflect);
    }
    for (size_t c = 0; c < atlas_.charts.size(); ++c) {
      for (const int t : atlas_.charts[c].triangles) {
        chart_of_triangle_[atlas_.charts[c].batch][t] = static_cast<int>(c);
      }
    }
    const int threads = settings_.threads > 0
                            ? settings_.threads
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    const auto no_init = [](int) { return Status::Ok(); };
    const size_t n = atlas_.charts.size();
    MF_RETURN_IF_ERROR(ForEachParallel(n, threads, no_init, [this](int, size_t c) {
      Prepare(atlas_.charts[c]);
      Direct(atlas_.charts[c]);
      return Status::Ok();
    }));
    const int bounces = world_.lighting.bounces;
    if (bounces > 1) {  // every gather ray's hit is kept for the later bounces
      slot_.assign(texels, 0);
      size_t used = 0;
      for (size_t i = 0; i < texels; ++i) {
        if (state_[i] != kUnused) slot_[i] = static_cast<uint32_t>(used++);
      }
      hits_.assign(used * static_cast<size_t>(settings_.gather_samples), kNoHit);
      open_.assign(texels, 0.0);
      exitant_.assign(texels * 3, 0.0);
    }
    MF_RETURN_IF_ERROR(ForEachParallel(n, threads, no_init, [this](int, size_t c) {
      Gather(atlas_.charts[c]);
      return Status::Ok();
    }));
    const auto finish = [&](std::vector<float>* lit, bool last) {
      lit->assign(texels * 3, 0.0f);
      return ForEachParallel(n, threads, no_init, [this, lit, last](int, size_t c) {
        Finish(atlas_.charts[c], last, lit);
        return Status::Ok();
      });
    };
    // Bounce b gathers the light of bounce b - 1 (direct light plus the
    // smoothed indirect light, inside texels filled) through the same rays.
    std::vector<float> lit;
    for (int b = 2; b <= bounces; ++b) {
      MF_RETURN_IF_ERROR(finish(&lit, false));
      MF_RETURN_IF_ERROR(ForEachParallel(n, threads, no_init, [&](int, size_t c) {
        Exitant(atlas_.charts[c], lit);
        return Status::Ok();
      }));
      const bool last = b == bounces;
      MF_RETURN_IF_ERROR(ForEachParallel(n, threads, no_init, [&, last](int, size_t c) {
        Bounce(atlas_.charts[c], last);
        return Status::Ok();
      }));
    }
    return finish(&out->texels, true);
  }

 private:
  size_t Index(const Chart& c, int i, int j) const {
    return static_cast<size_t>(c.y + j) * atlas_.width + (c.x + i);
  }

  // Sample point and normal of every texel the chart's triangles reach.
  void Prepare(const Chart& c) {
    const worlds::MeshBatch& b = mesh_.batches[c.batch];
    const double texel = c.texel;
    std::vector<std::array<Vector2d, 3>> tri2(c.triangles.size());
    for (size_t k = 0; k < c.triangles.size(); ++k) {
      for (int a = 0; a < 3; ++a) {
        const Vector3d p = Position(b, b.indices[3 * c.triangles[k] + a]);
        tri2[k][a] = {p.dot(c.u_axis), p.dot(c.v_axis)};
      }
    }
    const double reach2 = std::pow(1.5 * texel, 2) * 2.0;
    for (int j = 0; j < c.h; ++j) {
      for (int i = 0; i < c.w; ++i) {
        const Vector2d centre(c.u0 + (i + 0.5) * texel, c.v0 + (j + 0.5) * texel);
        double best_d2 = std::numeric_limits<double>::infinity();
        Vector2d best;
        size_t best_k = 0;
        for (size_t k = 0; k < tri2.size(); ++k) {
          const Vector2d q = ClosestOnTriangle(centre, tri2[k][0], tri2[k][1], tri2[k][2]);
          const double d2 = (q - centre).squaredNorm();
          if (d2 < best_d2) {
            best_d2 = d2;
            best = q;
            best_k = k;
            if (d2 == 0.0) break;
          }
        }
        if (!(best_d2 <= reach2)) continue;
        const auto& t = tri2[best_k];
        if (best_d2 > 0.0) {  // off the triangle: step 0.1 mm inside it
          const Vector2d centroid = (t[0] + t[1] + t[2]) / 3.0;
          const Vector2d to = centroid - best;
          if (to.norm() > 1e-4) best += to.normalized() * 1e-4;
        }
        // Interpolated vertex normal (smooth props); flat faces: the plane's.
        const auto cross = [](const Vector2d& u, const Vector2d& v) {
          return u.x() * v.y() - u.y() * v.x();
        };
        const double area = cross(t[1] - t[0], t[2] - t[0]);
        Vector3d normal = c.normal;
        if (std::abs(area) > 1e-18) {
          const double w1 = cross(best - t[0], t[2] - t[0]) / area;
          const double w2 = cross(t[1] - t[0], best - t[0]) / area;
          const int tri = c.triangles[best_k];
          const Vector3d n = (1 - w1 - w2) * Normal(b, b.indices[3 * tri]) +
                             w1 * Normal(b, b.indices[3 * tri + 1]) +
                             w2 * Normal(b, b.indices[3 * tri + 2]);
          if (n.norm() > 1e-9 && n.dot(c.normal) > 0) normal = n.normalized();
        }
        const size_t index = Index(c, i, j);
        state_[index] = kValid;
        samples_[index].p = best.x() * c.u_axis + best.y() * c.v_axis + c.offset * c.normal;
        samples_[index].n = normal;
      }
    }
  }

  // fn(atlas index, sample, ray origin) for every texel of chart `c` that
  // its triangles reach.
  template <typename Fn>
  void ForEachUsedTexel(const Chart& c, Fn fn) {
    for (int j = 0; j < c.h; ++j) {
      for (int i = 0; i < c.w; ++i) {
        const size_t index = Index(c, i, j);
        if (state_[index] == kUnused) continue;
        const TexelSample& s = samples_[index];
        fn(index, s, Vector3d(s.p + kRayOffset * s.n));
      }
    }
  }

  Random TexelRandom(size_t index, uint64_t stream) const {
    return Random{index * 0x9e3779b97f4a7c15ull ^ (stream << 56)};
  }

  void Direct(const Chart& c) {
    ForEachUsedTexel(c, [&](size_t index, const TexelSample& s, const Vector3d& org) {
        Random rng = TexelRandom(index, 1);
        Vector3d light = Vector3d::Zero();
        for (const worlds::Light& l : world_.lighting.lights) {
          const Vector3d radiance = l.color * l.intensity;
          if (l.type == worlds::Light::Type::kDirectional) {
            const Vector3d to_light = -l.direction.normalized();
            const double cosine = s.n.dot(to_light);
            if (cosine > 0 &&
                !Occluded(embree_.scene, org, to_light, std::numeric_limits<float>::infinity())) {
              light += radiance * cosine;
            }
            continue;
          }
          if ((l.position - s.p).norm() > l.range + l.radius) continue;  // beyond its window
          const int count = l.radius > 0 ? settings_.light_samples : 1;
          const double r1 = rng.Uniform(), r2 = rng.Uniform();
          const AngleSet::Shift shift = AngleSet::MakeShift(r1, r2);
          // Sample k's direction, distance and unshadowed contribution.
          struct LightSample {  // trivial: an array of them costs nothing to make
            double dir[3];
            double d, value;  // value 0: the light is behind the surface
          };
          const auto sample = [&](int k) {
            Vector3d q = l.position;
            if (l.radius > 0) {  // uniform on the sphere, stratified
              double cos_phi, sin_phi, v;
              light_set_.Point(k, shift, &cos_phi, &sin_phi, &v);
              const double z = 1.0 - 2.0 * v, r = std::sqrt(std::max(0.0, 1.0 - z * z));
              q += l.radius * Vector3d(r * cos_phi, r * sin_phi, z);
            }
            const Vector3d to = q - org;
            const double d2 = std::max(to.squaredNorm(), 1e-12);
            LightSample ls;
            ls.d = std::sqrt(d2);
            for (int a = 0; a < 3; ++a) ls.dir[a] = to[a] / ls.d;
            const double cosine = s.n.dot(to) / ls.d;
            ls.value = cosine > 0 ? PointLightFalloff(l, d2) * cosine : 0.0;
            return ls;
          };
          const auto occluded = [&](const LightSample& ls) {
            return Occluded(embree_.scene, org, Vector3d(ls.dir[0], ls.dir[1], ls.dir[2]), ls.d);
          };
          // Shadow rays for the P probes first (samples round(m (n-1)/(P-1))
          // of the n, m = 0..P-1: with 4 of 16, samples 0, 5, 10 and 15, which
          // span both coordinates of the Hammersley set); when
          // they all agree, the texel is fully lit or fully shadowed and the
          // other samples take the same visibility. Only texels in a
          // penumbra trace every sample.
          const int probe_count = settings_.shadow_probes;
          const bool probing = probe_count > 1 && count >= 2 * probe_count;
          LightSample samples[kMaxLightSamples];
          int8_t seen[kMaxLightSamples];  // -1 untraced, 0 occluded, 1 visible
          std::fill(seen, seen + count, static_cast<int8_t>(-1));
          int probes = 0, visible = 0;
          if (probing) {
            for (int m = 0; m < probe_count; ++m) {
              const int k = (m * (count - 1) + (probe_count - 1) / 2) / (probe_count - 1);
              samples[k] = sample(k);
              seen[k] = 0;
              if (samples[k].value <= 0) continue;
              ++probes;
              seen[k] = occluded(samples[k]) ? 0 : 1;
              visible += seen[k];
            }
          }
          const bool agree = probing && probes > 0 && (visible == 0 || visible == probes);
          if (agree && visible == 0) continue;  // fully shadowed
          double sum = 0;
          for (int k = 0; k < count; ++k) {
            if (seen[k] < 0) {
              samples[k] = sample(k);
              if (samples[k].value <= 0) continue;
              seen[k] = agree || !occluded(samples[k]) ? 1 : 0;
            }
            if (seen[k] > 0) sum += samples[k].value;
          }
          light += radiance * (sum / count);
        }
        direct_[index] = light;
    });
  }

  void Gather(const Chart& c) {
    const int n = settings_.gather_samples;
    ForEachUsedTexel(c, [&](size_t index, const TexelSample& s, const Vector3d& org) {
        Vector3d t, bt;
        Basis(s.n, &t, &bt);
        Random rng = TexelRandom(index, 2);
        const double r1 = rng.Uniform(), r2 = rng.Uniform();
        const AngleSet::Shift shift = AngleSet::MakeShift(r1, r2);
        Vector3d bounce = Vector3d::Zero();
        int occluded = 0, back = 0;
        uint32_t* hits = hits_.empty() ? nullptr : &hits_[slot_[index] * static_cast<size_t>(n)];
        for (int k = 0; k < n; ++k) {
          double cos_phi, sin_phi, v;
          gather_set_.Point(k, shift, &cos_phi, &sin_phi, &v);
          const double r = std::sqrt(v);
          const Vector3d dir =
              (r * cos_phi * t + r * sin_phi * bt + std::sqrt(1.0 - v) * s.n).normalized();
          RTCIntersectContext context;
          rtcInitIntersectContext(&context);
          RTCRayHit hit{};
          hit.ray.org_x = static_cast<float>(org.x());
          hit.ray.org_y = static_cast<float>(org.y());
          hit.ray.org_z = static_cast<float>(org.z());
          hit.ray.dir_x = static_cast<float>(dir.x());
          hit.ray.dir_y = static_cast<float>(dir.y());
          hit.ray.dir_z = static_cast<float>(dir.z());
          hit.ray.tnear = 0.0f;
          hit.ray.tfar = std::numeric_limits<float>::infinity();
          hit.ray.mask = 0xFFFFFFFFu;
          hit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(embree_.scene, &context, &hit);
          if (hit.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
          if (hit.ray.tfar < settings_.ao_distance_m) ++occluded;
          const int batch = embree_.batch_of_geometry[hit.hit.geomID];
          const int chart_index = chart_of_triangle_[batch][hit.hit.primID];
          const Chart& hc = atlas_.charts[chart_index];
          if (dir.dot(hc.normal) > 0) {
            ++back;
            continue;
          }
          const Vector3d p = org + static_cast<double>(hit.ray.tfar) * dir;
          const int hi = std::clamp(
              static_cast<int>(std::floor((p.dot(hc.u_axis) - hc.u0) / hc.texel)), 0,
              hc.w - 1);
          const int hj = std::clamp(
              static_cast<int>(std::floor((p.dot(hc.v_axis) - hc.v0) / hc.texel)), 0,
              hc.h - 1);
          bounce += albedo_[batch].cwiseProduct(direct_[Index(hc, hi, hj)] + emission_[batch]);
          if (hits) hits[k] = static_cast<uint32_t>(Index(hc, hi, hj));
        }
        if (back > kInsideBackFraction * n) state_[index] = kInside;
        const double open = 1.0 - static_cast<double>(occluded) / n;
        if (hits) {  // more bounces follow: the ambient term comes with the last
          open_[index] = open;
          indirect_[index] = bounce / n;
        } else {
          indirect_[index] = bounce / n + Vector3d::Constant(world_.lighting.ambient * open);
        }
    });
  }

  // The light leaving each texel of chart `c` (over pi): its albedo times
  // the light `lit` it receives (the previous bounce's lightmap) plus its
  // emission, as the first bounce reads it.
  void Exitant(const Chart& c, const std::vector<float>& lit) {
    const Vector3d& albedo = albedo_[c.batch];
    const Vector3d& emission = emission_[c.batch];
    for (int j = 0; j < c.h; ++j) {
      for (int i = 0; i < c.w; ++i) {
        const size_t h = Index(c, i, j);
        const Vector3d light(lit[3 * h], lit[3 * h + 1], lit[3 * h + 2]);
        const Vector3d out = albedo.cwiseProduct(light + emission);
        for (int a = 0; a < 3; ++a) exitant_[3 * h + a] = out[a];
      }
    }
  }

  // A later bounce: each kept gather ray picks up the exitant light of the
  // texel it hit. The last bounce adds the ambient term times the openness.
  void Bounce(const Chart& c, bool last) {
    const int n = settings_.gather_samples;
    ForEachUsedTexel(c, [&](size_t index, const TexelSample&, const Vector3d&) {
      const uint32_t* hits = &hits_[slot_[index] * static_cast<size_t>(n)];
      Vector3d bounce = Vector3d::Zero();
      for (int k = 0; k < n; ++k) {
        if (hits[k] == kNoHit) continue;
        const double* e = &exitant_[3 * static_cast<size_t>(hits[k])];
        bounce += Vector3d(e[0], e[1], e[2]);
      }
      indirect_[index] = bounce / n;
      if (last) indirect_[index] += Vector3d::Constant(world_.lighting.ambient * open_[index]);
    });
  }

  // Indirect light smoothed over the (2 kIndirectSmoothRadius + 1)^2 valid
  // texels around (it is the noisy part), plus direct light; texels inside
  // geometry take their valid 3 x 3 neighbours'. In the `last` lightmap a
  // glossy material also reflects its surroundings: `specular` times the
  // indirect light (the cosine-weighted mean radiance arriving from the
  // scene's surfaces; the lights' own reflection is the run-time highlight),
  // over the albedo because the shader multiplies the lightmap by it.
  void Finish(const Chart& c, bool last, std::vector<float>* texels) {
    const Vector3d reflect = last ? reflect_[c.batch] : Vector3d::Zero();
    std::vector<Vector3d> total(static_cast<size_t>(c.w) * c.h, Vector3d::Zero());
    std::vector<uint8_t> state(total.size(), kUnused);
    // Mean of value(a, b) over the texels within `r` of (i, j) in the chart
    // (a square) for which use(a, b); false when there is none.
    const auto mean_around = [&c](int i, int j, int r, const auto& use, const auto& value,
                                  Vector3d* mean) {
      Vector3d sum = Vector3d::Zero();
      int count = 0;
      for (int b = std::max(0, j - r); b <= std::min(c.h - 1, j + r); ++b) {
        for (int a = std::max(0, i - r); a <= std::min(c.w - 1, i + r); ++a) {
          if (!use(a, b)) continue;
          sum += value(a, b);
          ++count;
        }
      }
      if (count > 0) *mean = sum / count;
      return count > 0;
    };
    for (int j = 0; j < c.h; ++j) {
      for (int i = 0; i < c.w; ++i) {
        const size_t index = Index(c, i, j);
        state[static_cast<size_t>(j) * c.w + i] = state_[index];
        if (state_[index] != kValid) continue;
        Vector3d indirect = Vector3d::Zero();
        mean_around(
            i, j, kIndirectSmoothRadius, [&](int a, int b) { return state_[Index(c, a, b)] == kValid; },
            [&](int a, int b) { return indirect_[Index(c, a, b)]; }, &indirect);
        total[static_cast<size_t>(j) * c.w + i] =
            direct_[index] + indirect + reflect.cwiseProduct(indirect);
      }
    }
    // Fill texels inside geometry from valid neighbours, a ring at a time.
    for (int pass = 0; pass < 4; ++pass) {
      std::vector<uint8_t> next = state;
      bool changed = false;
      for (int j = 0; j < c.h; ++j) {
        for (int i = 0; i < c.w; ++i) {
          const size_t k = static_cast<size_t>(j) * c.w + i;
          if (state[k] != kInside) continue;
          const auto local = [&c](int a, int b) { return static_cast<size_t>(b) * c.w + a; };
          if (!mean_around(
                  i, j, 1, [&](int a, int b) { return state[local(a, b)] == kValid; },
                  [&](int a, int b) { return total[local(a, b)]; }, &total[k])) {
            continue;
          }
          next[k] = kValid;
          changed = true;
        }
      }
      state.swap(next);
      if (!changed) break;
    }
    for (int j = 0; j < c.h; ++j) {
      for (int i = 0; i < c.w; ++i) {
        const size_t k = static_cast<size_t>(j) * c.w + i;
        // Inside texels no valid neighbour reached keep their own light.
        const Vector3d v = state[k] == kInside ? Vector3d(direct_[Index(c, i, j)] +
                                                          indirect_[Index(c, i, j)])
                                               : total[k];
        for (int a = 0; a < 3; ++a) (*texels)[3 * Index(c, i, j) + a] = static_cast<float>(v[a]);
      }
    }
  }

  const worlds::World& world_;
  const worlds::SceneMesh& mesh_;
  const BakeSettings& settings_;
  Atlas atlas_;
  const AngleSet light_set_, gather_set_;
  Embree embree_;
  std::vector<std::vector<int>> chart_of_triangle_;  // per batch, per triangle
  std::vector<Vector3d> albedo_, emission_;          // per batch
  std::vector<Vector3d> reflect_;  // per batch: specular / albedo (0: matte)
  std::vector<uint8_t> state_;                       // per atlas texel
  std::vector<TexelSample> samples_;
  std::vector<Vector3d> direct_, indirect_;
  // Later bounces only (lighting.bounces > 1): per used texel its slot, the
  // atlas texel each of its gather rays hit (kNoHit: none, or a back face),
  // and its openness; per atlas texel the light it sends out.
  static constexpr uint32_t kNoHit = 0xFFFFFFFFu;
  std::vector<uint32_t> slot_, hits_;
  std::vector<double> open_;
  std::vector<double> exitant_;  // RGB per atlas texel
};

}  // namespace

Status BakeSettings::Check() const {
  return OptionCheck("bake")
      .In("texel_m", texel_m, 0.01, 1.0, OptionCheck::kClosed, "m")
      .InRange("light_samples", light_samples, 1, kMaxLightSamples)
      .InRange("gather_samples", gather_samples, 1, 1024)
      .InRange("shadow_probes", shadow_probes, 0, 64)
      .That(ao_distance_m > 0, "ao_distance_m", "> 0", FormatOptionValue(ao_distance_m))
      .InRange("threads", threads, 0, 256)
      .AtLeast("max_texels", max_texels, 1);
}

Eigen::Vector3d MeanAlbedo(const worlds::Material& material) {
  using Kind = worlds::Material::Kind;
  switch (material.kind) {
    case Kind::kTiles: return 0.9 * material.color + 0.1 * material.color2;
    case Kind::kWood: return 0.5 * (material.color + material.color2);
    default: return material.color;
  }
}

Result<LightmapLayout> BuildLightmapLayout(const worlds::SceneMesh& mesh,
                                           const BakeSettings& settings) {
  MF_RETURN_IF_ERROR(settings.Check());
  MF_ASSIGN_OR_RETURN(auto atlas, Layout(mesh, settings));
  return CornerUvs(mesh, atlas);
}

Result<Lightmap> BakeLightmap(const worlds::World& world, const worlds::SceneMesh& mesh,
                              const BakeSettings& settings) {
  MF_RETURN_IF_ERROR(settings.Check());
  MF_ASSIGN_OR_RETURN(auto atlas, Layout(mesh, settings));
  Lightmap out;
  out.layout = CornerUvs(mesh, atlas);
  Baker baker(world, mesh, settings, std::move(atlas));
  MF_RETURN_IF_ERROR(baker.Run(&out));
  return out;
}

}  // namespace monofrontier::renderer
