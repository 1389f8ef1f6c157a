#include "oracle/oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "worlds/polygon.h"

namespace monofrontier::oracle {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Shrinks each cell by this much (metres) in the conservative raster so that
// a footprint merely touching a cell's side does not occupy it.
constexpr double kRasterEps = 1e-7;
constexpr long kMaxCells = 16L * 1000 * 1000;

std::string Number(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double PointSegmentDistance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

double BoundaryDistance(const Vector2d& p, const std::vector<Vector2d>& poly) {
  double best = kInf;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    best = std::min(best, PointSegmentDistance(p, poly[j], poly[i]));
  }
  return best;
}

// Closed segments ab and cd share a point.
bool SegmentsIntersect(const Vector2d& a, const Vector2d& b, const Vector2d& c,
                       const Vector2d& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  const auto on = [](const Vector2d& p, const Vector2d& q, const Vector2d& r, double o) {
    return o == 0 && std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4);
}

bool SegmentHitsPolygon(const Vector2d& a, const Vector2d& b, const std::vector<Vector2d>& poly) {
  if (worlds::PointInPolygon(a, poly) || worlds::PointInPolygon(b, poly)) return true;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if (SegmentsIntersect(a, b, poly[j], poly[i])) return true;
  }
  return false;
}

}  // namespace

Status OracleOptions::Check() const {
  OptionCheck check("oracle");
  const auto positive = [&check](const char* name, double v) {
    check.That(v > 0 && std::isfinite(v), name, "> 0 metres", v);
  };
  const auto non_negative = [&check](const char* name, double v) {
    check.That(v >= 0 && std::isfinite(v), name, ">= 0 metres", v);
  };
  positive("cell_m", cell_m);
  positive("range_m", range_m);
  non_negative("frontier_radius_m", frontier_radius_m);
  non_negative("robot_radius_m", robot_radius_m);
  non_negative("occlusion_radius_m", occlusion_radius_m);
  check.That(label_version == 1 || label_version == 2, "label_version", "1 or 2", label_version);
  positive("robot_height_m", robot_height_m);
  check.That(std::isfinite(min_edge_height_m), "min_edge_height_m",
             "finite (< 0: the camera height)", min_edge_height_m);
  return check;
}

Result<Oracle> Oracle::Create(const worlds::World& world, const CameraIntrinsics& intrinsics,
                              const CameraMount& mount, const OracleOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  MF_RETURN_IF_ERROR(intrinsics.Check());
  MF_RETURN_IF_ERROR(mount.Check());
  if (world.floor.polygon.size() < 3) return Error{"oracle: the world has no floor polygon"};

  Oracle oracle;
  oracle.floor_ = world.floor.polygon;
  oracle.intrinsics_ = intrinsics;
  oracle.mount_ = mount;
  oracle.options_ = options;

  // Field of view and the undistorted image bounds (to reject points that
  // the Brown model folds back into the image from far outside it).
  const Distortion& dist = intrinsics.distortion;
  const auto undistort = [&](double u, double v) {
    const Vector2d distorted((u - intrinsics.cx) / intrinsics.fx,
                             (v - intrinsics.cy) / intrinsics.fy);
    Vector2d n = distorted;
    if (!dist.IsZero() && !dist.Undistort(distorted, &n)) n = distorted;
    return n;
  };
  const double u_left = -0.5, u_right = intrinsics.width - 0.5;
  const double v_top = -0.5, v_bottom = intrinsics.height - 0.5;
  const double cos_pitch = std::cos(mount.pitch);
  oracle.fov_right_ = std::atan(undistort(u_right, intrinsics.cy).x() * cos_pitch);
  oracle.fov_left_ = std::atan(-undistort(u_left, intrinsics.cy).x() * cos_pitch);
  Vector2d lo = Vector2d::Constant(kInf), hi = -lo;
  constexpr int kBorderSamples = 64;
  for (int k = 0; k <= kBorderSamples; ++k) {
    const double fu = u_left + (u_right - u_left) * k / kBorderSamples;
    const double fv = v_top + (v_bottom - v_top) * k / kBorderSamples;
    for (const Vector2d& n : {undistort(fu, v_top), undistort(fu, v_bottom),
                              undistort(u_left, fv), undistort(u_right, fv)}) {
      lo = lo.cwiseMin(n);
      hi = hi.cwiseMax(n);
    }
  }
  const Vector2d pad = 0.02 * (hi - lo);
  oracle.norm_lo_ = lo - pad;
  oracle.norm_hi_ = hi + pad;

  oracle.footprints_ = worlds::ObstacleFootprints(world, options.robot_height_m);
  const double min_height = options.min_edge_height_m < 0 ? mount.height : options.min_edge_height_m;
  for (const worlds::VerticalEdge& edge : worlds::CandidateVerticalEdges(world, min_height)) {
    const bool window = edge.kind == EdgeKind::kWindowFrame;
    if (window ? options.include_window_frames : edge.z_bottom <= kFloorEdgeTolerance) {
      oracle.edges_.push_back(edge);
    }
  }

  // Grid extent: floor polygon and footprints, two cells of margin.
  lo = Vector2d::Constant(kInf);
  hi = -lo;
  for (const Vector2d& p : world.floor.polygon) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  for (const worlds::Footprint& f : oracle.footprints_) {
    Vector2d flo = Vector2d::Constant(kInf), fhi = -flo;
    for (const Vector2d& p : f.polygon) flo = flo.cwiseMin(p), fhi = fhi.cwiseMax(p);
    oracle.footprint_bounds_.emplace_back(flo.x(), flo.y(), fhi.x(), fhi.y());
    lo = lo.cwiseMin(flo);
    hi = hi.cwiseMax(fhi);
  }
  const double cell = options.cell_m;
  oracle.origin_ = lo - Vector2d::Constant(2 * cell);
  const double cols = std::ceil((hi.x() - lo.x()) / cell) + 4;
  const double rows = std::ceil((hi.y() - lo.y()) / cell) + 4;
  if (!(cols * rows <= static_cast<double>(kMaxCells))) {
    return Error{"oracle: grid of " + Number(cols) + " x " + Number(rows) +
                 " cells is too large (at most " + Number(static_cast<double>(kMaxCells)) +
                 "): raise cell_m"};
  }
  oracle.cols_ = static_cast<int>(cols);
  oracle.rows_ = static_cast<int>(rows);
  oracle.BuildGrid();
  oracle.ComputeTraversable();
  oracle.Reset();
  return Result<Oracle>(std::move(oracle));
}

Eigen::Vector2i Oracle::CellOf(const Vector2d& p) const {
  // Clamped far outside the grid so that the int conversion stays defined.
  const auto index = [&](double v, double o) {
    return static_cast<int>(std::clamp(std::floor((v - o) / options_.cell_m), -1e9, 1e9));
  };
  return {index(p.x(), origin_.x()), index(p.y(), origin_.y())};
}

Vector2d Oracle::CellCenter(int col, int row) const {
  return origin_ + options_.cell_m * Vector2d(col + 0.5, row + 0.5);
}

void Oracle::BuildGrid() {
  const double cell = options_.cell_m;
  occupancy_ = cv::Mat(rows_, cols_, CV_8UC1, cv::Scalar(128));
  // Inside the building: cell centre inside the floor polygon (even-odd, as
  // worlds::PointInPolygon), one scanline per row.
  const auto& floor = floor_;
  std::vector<double> crossings;
  for (int r = 0; r < rows_; ++r) {
    const double y = origin_.y() + (r + 0.5) * cell;
    crossings.clear();
    for (size_t i = 0, j = floor.size() - 1; i < floor.size(); j = i++) {
      const Vector2d& a = floor[i];
      const Vector2d& b = floor[j];
      if ((a.y() > y) != (b.y() > y)) {
        crossings.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
      }
    }
    std::sort(crossings.begin(), crossings.end());
    uint8_t* row = occupancy_.ptr<uint8_t>(r);
    size_t above = 0;  // crossings with x <= the cell centre
    for (int c = 0; c < cols_; ++c) {
      const double x = origin_.x() + (c + 0.5) * cell;
      while (above < crossings.size() && crossings[above] <= x) ++above;
      if ((crossings.size() - above) % 2 == 1) row[c] = 0;
    }
  }

  // Conservative raster of the footprints: per row, the x-range of the
  // polygon clipped to the row's band.
  std::vector<std::pair<int, int>> pairs;  // (cell index, footprint)
  for (size_t k = 0; k < footprints_.size(); ++k) {
    const Eigen::Vector4d& b = footprint_bounds_[k];
    const int r0 = std::max(0, static_cast<int>(std::floor((b[1] - origin_.y()) / cell)));
    const int r1 = std::min(rows_ - 1, static_cast<int>(std::floor((b[3] - origin_.y()) / cell)));
    for (int r = r0; r <= r1; ++r) {
      const double y0 = origin_.y() + r * cell + kRasterEps;
      const double y1 = origin_.y() + (r + 1) * cell - kRasterEps;
      const auto band =
          worlds::ClipPolygonToSlab(footprints_[k].polygon, Vector2d(0, 0), Vector2d(0, 1), y0, y1);
      if (band.empty()) continue;
      double xmin = kInf, xmax = -kInf;
      for (const Vector2d& p : band) xmin = std::min(xmin, p.x()), xmax = std::max(xmax, p.x());
      const int c0 = std::max(0, static_cast<int>(std::floor((xmin - origin_.x() + kRasterEps) / cell)));
      const int c1 = std::min(
          cols_ - 1, static_cast<int>(std::ceil((xmax - origin_.x() - kRasterEps) / cell)) - 1);
      uint8_t* row = occupancy_.ptr<uint8_t>(r);
      for (int c = c0; c <= c1; ++c) {
        row[c] = 255;
        pairs.emplace_back(r * cols_ + c, static_cast<int>(k));
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  cell_poly_start_.assign(static_cast<size_t>(rows_) * cols_ + 1, 0);
  for (const auto& [index, k] : pairs) ++cell_poly_start_[index + 1];
  for (size_t i = 1; i < cell_poly_start_.size(); ++i) cell_poly_start_[i] += cell_poly_start_[i - 1];
  cell_polys_.resize(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) cell_polys_[i] = pairs[i].second;
}

void Oracle::ComputeTraversable() {
  const double cell = options_.cell_m;
  const double radius = options_.robot_radius_m;
  cv::Mat free = occupancy_ == 0;
  cv::Mat distance;  // cells, centre to the nearest non-free centre
  cv::distanceTransform(free, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  traversable_ = cv::Mat::zeros(rows_, cols_, CV_8UC1);
  // Every obstacle point lies in an occupied cell, within 0.71 cells of its
  // centre: outside this band around the radius the transform decides; in it
  // the exact polygon distance does.
  constexpr double kBand = 1.0;  // cells
  const double r_cells = radius / cell;
  for (int r = 0; r < rows_; ++r) {
    const uint8_t* f = free.ptr<uint8_t>(r);
    const float* dist = distance.ptr<float>(r);
    uint8_t* out = traversable_.ptr<uint8_t>(r);
    for (int c = 0; c < cols_; ++c) {
      if (f[c] == 0) continue;
      if (radius <= 0 || dist[c] - kBand >= r_cells) {
        out[c] = 255;
        continue;
      }
      if (dist[c] + kBand < r_cells) continue;
      const Vector2d p = CellCenter(c, r);
      double d = BoundaryDistance(p, floor_);
      for (size_t k = 0; k < footprints_.size() && d >= radius; ++k) {
        const Eigen::Vector4d& b = footprint_bounds_[k];
        if (p.x() < b[0] - radius || p.x() > b[2] + radius || p.y() < b[1] - radius ||
            p.y() > b[3] + radius) {
          continue;
        }
        const auto& poly = footprints_[k].polygon;
        if (worlds::PointInPolygon(p, poly)) d = 0;
        else d = std::min(d, BoundaryDistance(p, poly));
      }
      if (d >= radius) out[c] = 255;
    }
  }
  const int labels = cv::connectedComponents(traversable_, components_, 4, CV_32S);
  frontier_per_component_.assign(static_cast<size_t>(std::max(labels, 1)), 0);
}

void Oracle::Reset() {
  known_ = cv::Mat::zeros(rows_, cols_, CV_8UC1);
  frontier_candidate_ = cv::Mat::zeros(rows_, cols_, CV_8UC1);
  std::fill(frontier_per_component_.begin(), frontier_per_component_.end(), 0);
  stamp_.assign(static_cast<size_t>(rows_) * cols_, 0);
  stamp_now_ = 0;
  known_count_ = 0;
  frame_ = 0;
  robot_component_ = 0;
}

namespace {

// Visits the grid cells a segment from `from` along unit `dir` crosses, for
// t in [0, length] (Amanatides & Woo). Where the segment passes exactly
// through a cell corner both side cells are visited too. `visit(col, row)`
// returns false to stop; returns false if stopped.
template <typename Visit>
bool Traverse(const Vector2d& origin, double cell, const Vector2d& from, const Vector2d& dir,
              double length, Visit visit) {
  const double gx = (from.x() - origin.x()) / cell, gy = (from.y() - origin.y()) / cell;
  int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
  const int sx = dir.x() > 0 ? 1 : -1, sy = dir.y() > 0 ? 1 : -1;
  const double ax = std::abs(dir.x()), ay = std::abs(dir.y());
  double tx = ax > 1e-15 ? ((sx > 0 ? ix + 1 - gx : gx - ix) * cell) / ax : kInf;
  double ty = ay > 1e-15 ? ((sy > 0 ? iy + 1 - gy : gy - iy) * cell) / ay : kInf;
  const double dtx = ax > 1e-15 ? cell / ax : kInf, dty = ay > 1e-15 ? cell / ay : kInf;
  constexpr double kTie = 1e-9;  // metres
  if (!visit(ix, iy)) return false;
  while (true) {
    const double t = std::min(tx, ty);
    if (t > length) return true;
    if (std::abs(tx - ty) < kTie) {
      if (!visit(ix + sx, iy) || !visit(ix, iy + sy)) return false;
      ix += sx, iy += sy;
      tx += dtx, ty += dty;
    } else if (tx < ty) {
      ix += sx;
      tx += dtx;
    } else {
      iy += sy;
      ty += dty;
    }
    if (!visit(ix, iy)) return false;
  }
}

}  // namespace

void Oracle::MarkVisible(const Vector2d& camera, double yaw, std::vector<int>* newly_known) {
  const double cell = options_.cell_m;
  // Rays end at the grid's border anyway: a huge range costs no more rays.
  const double range = std::min(options_.range_m, cell * std::hypot(cols_, rows_));
  const double fov = fov_left_ + fov_right_;
  // Rays half a cell apart at full range.
  const int rays = std::max(2, static_cast<int>(std::ceil(fov * range / (0.5 * cell))) + 1);
  const Eigen::Vector2i start = CellOf(camera);
  for (int i = 0; i < rays; ++i) {
    const double a = yaw - fov_right_ + fov * i / (rays - 1);
    const Vector2d dir(std::cos(a), std::sin(a));
    Traverse(origin_, cell, camera, dir, range, [&](int c, int r) {
      if (!InGrid(c, r)) return false;
      const uint8_t occ = occupancy_.at<uint8_t>(r, c);
      if (occ == 255) return c == start.x() && r == start.y();  // the camera's own cell
      if (occ == 0) {
        uint8_t& k = known_.at<uint8_t>(r, c);
        if (k == 0) {
          k = 255;
          newly_known->push_back(r * cols_ + c);
        }
      }
      return true;
    });
  }
}

bool Oracle::IsFrontierCandidate(int index) const {
  const uint8_t* known = known_.ptr<uint8_t>();
  const uint8_t* trav = traversable_.ptr<uint8_t>();
  const int* comp = components_.ptr<int>();
  if (known[index] == 0 || trav[index] == 0) return false;
  const int r = index / cols_, c = index % cols_;
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) {
      if ((dr == 0 && dc == 0) || !InGrid(c + dc, r + dr)) continue;
      const int n = index + dr * cols_ + dc;
      if (trav[n] != 0 && known[n] == 0 && comp[n] == comp[index]) return true;
    }
  }
  return false;
}

void Oracle::UpdateFrontier(const std::vector<int>& newly_known) {
  ++stamp_now_;
  uint8_t* frontier = frontier_candidate_.ptr<uint8_t>();
  const int* comp = components_.ptr<int>();
  for (const int index : newly_known) {
    const int r = index / cols_, c = index % cols_;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if (!InGrid(c + dc, r + dr)) continue;
        const int n = index + dr * cols_ + dc;
        if (stamp_[n] == stamp_now_) continue;
        stamp_[n] = stamp_now_;
        const bool now = IsFrontierCandidate(n);
        if (now == (frontier[n] != 0)) continue;
        frontier[n] = now ? 255 : 0;
        frontier_per_component_[comp[n]] += now ? 1 : -1;
      }
    }
  }
}

int Oracle::RobotComponent(const Vector2d& base) const {
  // A robot touching an obstacle (or in the one-cell band the grid loses)
  // belongs to the nearest traversable cell within 0.3 m.
  const Eigen::Vector2i cell = CellOf(base);
  const int reach = static_cast<int>(std::ceil(0.3 / options_.cell_m));
  int best = 0;
  double best_d = kInf;
  for (int dr = -reach; dr <= reach; ++dr) {
    for (int dc = -reach; dc <= reach; ++dc) {
      const int c = cell.x() + dc, r = cell.y() + dr;
      if (!InGrid(c, r) || traversable_.at<uint8_t>(r, c) == 0) continue;
      const double d = (CellCenter(c, r) - base).squaredNorm();
      if (d < best_d) best_d = d, best = components_.at<int>(r, c);
    }
  }
  return best;
}

bool Oracle::SegmentClear(const Vector2d& from, const Vector2d& to) const {
  const double length = (to - from).norm();
  const Vector2d dir = length > 0 ? Vector2d((to - from) / length) : Vector2d(1, 0);
  return Traverse(origin_, options_.cell_m, from, dir, length, [&](int c, int r) {
    if (!InGrid(c, r)) return true;
    const int index = r * cols_ + c;
    for (int i = cell_poly_start_[index]; i < cell_poly_start_[index + 1]; ++i) {
      if (SegmentHitsPolygon(from, to, footprints_[cell_polys_[i]].polygon)) return false;
    }
    return true;
  });
}

bool Oracle::InsideImage(const Vector3d& p, Vector2d* pixel) const {
  if (!(p.z() > 1e-6)) return false;
  if (!intrinsics_.distortion.IsZero()) {
    const Vector2d n = p.head<2>() / p.z();
    if ((n.array() < norm_lo_.array()).any() || (n.array() > norm_hi_.array()).any()) return false;
  }
  *pixel = intrinsics_.Project(p);
  return pixel->x() >= -0.5 && pixel->x() <= intrinsics_.width - 0.5 && pixel->y() >= -0.5 &&
         pixel->y() <= intrinsics_.height - 0.5;
}

bool Oracle::ProjectEdge(const Eigen::Isometry3d& cam_from_world, const worlds::VerticalEdge& edge,
                         Vector2d* bottom, Vector2d* top) const {
  const double z0 = edge.z_bottom, z1 = edge.height;
  Vector2d pixel;
  const auto inside = [&](double z) {
    return InsideImage(cam_from_world * Vector3d(edge.base.x(), edge.base.y(), z), &pixel);
  };
  constexpr int kSamples = 48;
  const auto z_at = [&](int k) { return z0 + (z1 - z0) * k / (kSamples - 1); };
  int first = -1, last = -1;
  for (int k = 0; k < kSamples; ++k) {
    if (inside(z_at(k))) {
      if (first < 0) first = k;
      last = k;
    }
  }
  if (first < 0) return false;
  // Bisection to the image border: `in` inside, `out` outside.
  const auto refine = [&](double in, double out) {
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (in + out);
      (inside(mid) ? in : out) = mid;
    }
    return in;
  };
  const double za = first > 0 ? refine(z_at(first), z_at(first - 1)) : z0;
  const double zb = last < kSamples - 1 ? refine(z_at(last), z_at(last + 1)) : z1;
  const auto project = [&](double z) {
    return intrinsics_.Project(cam_from_world * Vector3d(edge.base.x(), edge.base.y(), z));
  };
  *bottom = project(za);
  *top = project(zb);
  return true;
}

FrameTruth Oracle::Observe(const Pose2& base_pose) {
  if (!std::isfinite(base_pose.x) || !std::isfinite(base_pose.y) ||
      !std::isfinite(base_pose.yaw)) {
    // Nothing is seen from nowhere; the frame still counts.
    FrameTruth truth;
    truth.frame = frame_++;
    truth.known_cells = known_count_;
    robot_component_ = 0;
    return truth;
  }
  const Eigen::Isometry3d world_from_camera = WorldFromCamera(base_pose, mount_);
  const Vector2d camera = world_from_camera.translation().head<2>();
  std::vector<int> newly_known;
  MarkVisible(camera, base_pose.yaw, &newly_known);
  UpdateFrontier(newly_known);
  known_count_ += static_cast<int>(newly_known.size());
  robot_component_ = RobotComponent(Vector2d(base_pose.x, base_pose.y));

  FrameTruth truth;
  truth.frame = frame_++;
  truth.known_cells = known_count_;
  truth.frontier_cells = robot_component_ > 0 ? frontier_per_component_[robot_component_] : 0;

  const Eigen::Isometry3d cam_from_world = world_from_camera.inverse();
  const double cell = options_.cell_m;
  const double rf = options_.frontier_radius_m;
  const int reach = static_cast<int>(std::ceil(rf / cell)) + 1;
  for (const worlds::VerticalEdge& edge : edges_) {
    const Vector2d offset = edge.base - camera;
    const double distance = offset.norm();
    if (distance > options_.range_m) continue;
    EdgeTruth e;
    if (!ProjectEdge(cam_from_world, edge, &e.image_bottom, &e.image_top)) continue;
    if (distance > kEdgeOcclusionSlack &&
        !SegmentClear(camera, edge.base - offset * (kEdgeOcclusionSlack / distance))) {
      continue;
    }
    e.id = edge.id;
    e.kind = edge.kind;
    e.owner = edge.owner;
    e.base = edge.base;
    e.distance_m = distance;
    e.silhouette = Silhouette(camera, base_pose.yaw, edge.base);
    if (edge.kind != EdgeKind::kWindowFrame && robot_component_ > 0) {
      const Eigen::Vector2i center = CellOf(edge.base);
      const uint8_t* known = known_.ptr<uint8_t>();
      const uint8_t* trav = traversable_.ptr<uint8_t>();
      const int* comp = components_.ptr<int>();
      for (int dr = -reach; dr <= reach && !(e.frontier_v1 && e.frontier_v2); ++dr) {
        for (int dc = -reach; dc <= reach && !(e.frontier_v1 && e.frontier_v2); ++dc) {
          const int c = center.x() + dc, r = center.y() + dr;
          if (!InGrid(c, r) || frontier_candidate_.at<uint8_t>(r, c) == 0 ||
              components_.at<int>(r, c) != robot_component_ ||
              (CellCenter(c, r) - edge.base).norm() > rf) {
            continue;
          }
          e.frontier_v1 = true;
          // Version 2: an unknown traversable neighbour hidden by this edge.
          for (int nr = -1; nr <= 1 && !e.frontier_v2; ++nr) {
            for (int nc = -1; nc <= 1 && !e.frontier_v2; ++nc) {
              if ((nr == 0 && nc == 0) || !InGrid(c + nc, r + nr)) continue;
              const int n = (r + nr) * cols_ + (c + nc);
              if ((options_.silhouette_labels && !e.silhouette) || trav[n] == 0 || known[n] != 0 ||
                  comp[n] != robot_component_) {
                continue;
              }
              e.frontier_v2 = HiddenBy(camera, base_pose.yaw, n, edge.base);
            }
          }
        }
      }
    }
    e.frontier = options_.label_version == 1 ? e.frontier_v1 : e.frontier_v2;
    truth.visible_edges.push_back(std::move(e));
  }
  return truth;
}

bool Oracle::Silhouette(const Vector2d& camera, double yaw, const Vector2d& base) const {
  const Vector2d offset = base - camera;
  const double distance = offset.norm();
  // The base's depth along the camera's heading (the optical axis is level
  // up to the mount's pitch) sets the pixels' size there.
  const double depth = offset.dot(Vector2d(std::cos(yaw), std::sin(yaw)));
  const double beside_m = std::max(kSilhouetteMinOffset, kSilhouettePixels * depth / intrinsics_.fx);
  if (!(distance > beside_m)) return false;
  const Vector2d u = offset / distance, side(-u.y(), u.x());
  for (const double s : {-1.0, 1.0}) {
    const Vector2d beside = base + s * beside_m * side;
    const Vector2d dir = (beside - camera).normalized();
    // On beyond the base along the ray.
    const double reach =
        (beside - camera).norm() + std::max(kSilhouetteReach, kSilhouetteReachPerOffset * beside_m);
    if (SegmentClear(camera, camera + reach * dir)) return true;
  }
  return false;
}

bool Oracle::HiddenBy(const Vector2d& camera, double yaw, int unknown_index,
                      const Vector2d& base) const {
  const Vector2d target = CellCenter(unknown_index % cols_, unknown_index / cols_);
  const double length = (target - camera).norm();
  if (!(length > 0) || length > options_.range_m) return false;
  // Only a cell the camera would see but for the edge is hidden by it: one
  // inside this frame's field of view (outside it nothing hides anything).
  const double bearing = std::remainder(std::atan2(target.y() - camera.y(), target.x() - camera.x()) - yaw,
                                        2.0 * M_PI);
  if (bearing > fov_left_ || bearing < -fov_right_) return false;
  const Vector2d dir = (target - camera) / length;
  const double cell = options_.cell_m;
  const Eigen::Vector2i start = CellOf(camera);
  bool hidden = false;
  Traverse(origin_, cell, camera, dir, length, [&](int c, int r) {
    if (!InGrid(c, r)) return false;
    if (c == start.x() && r == start.y()) return true;  // the camera's own cell
    if (occupancy_.at<uint8_t>(r, c) != 255) return true;
    // The ray's entry point into this occupied cell: the slab intersection.
    const Vector2d lo = origin_ + cell * Vector2d(c, r);
    double t_enter = 0.0;
    for (int axis = 0; axis < 2; ++axis) {
      if (std::abs(dir[axis]) < 1e-15) continue;
      const double t0 = (lo[axis] - camera[axis]) / dir[axis];
      const double t1 = (lo[axis] + cell - camera[axis]) / dir[axis];
      t_enter = std::max(t_enter, std::min(t0, t1));
    }
    // The ray is blocked at an obstacle near the edge and passes the edge's
    // base within r_occ on the way: the edge's silhouette hides u. (The
    // closest approach, not the entry point, is held to r_occ: a ray
    // grazing a wall at a shallow angle enters the wall's cells well before
    // the corner it passes.)
    const double along = (base - camera).dot(dir);
    const double pass = (camera + std::clamp(along, 0.0, length) * dir - base).norm();
    hidden = along <= length && pass <= options_.occlusion_radius_m &&
             (camera + t_enter * dir - base).norm() <= options_.frontier_radius_m;
    return false;  // the first blocker decides
  });
  return hidden;
}

cv::Mat Oracle::FrontierMask() const {
  cv::Mat mask = cv::Mat::zeros(rows_, cols_, CV_8UC1);
  if (robot_component_ == 0) return mask;
  for (int r = 0; r < rows_; ++r) {
    const uint8_t* f = frontier_candidate_.ptr<uint8_t>(r);
    const int* comp = components_.ptr<int>(r);
    uint8_t* out = mask.ptr<uint8_t>(r);
    for (int c = 0; c < cols_; ++c) {
      if (f[c] != 0 && comp[c] == robot_component_) out[c] = 255;
    }
  }
  return mask;
}

}  // namespace monofrontier::oracle
