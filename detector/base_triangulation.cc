#include "detector/base_triangulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace monofrontier::detector {

namespace {

constexpr double kPi = 3.14159265358979323846;

double MedianOf(std::vector<double>* v) {
  const size_t n = v->size();
  std::nth_element(v->begin(), v->begin() + n / 2, v->end());
  const double hi = (*v)[n / 2];
  if (n % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v->begin(), v->begin() + n / 2));
}

}  // namespace

Status BaseTriangulationOptions::Check() const {
  OptionCheck check("base_triangulation");
  check.InRange("baseline_frames", baseline_frames, 1, 60)
      .Gt("min_bearing_change_deg", min_bearing_change_deg, 0)
      .InRange("median_frames", median_frames, 1, 60)
      .Ge("min_extension_px", min_extension_px, 0)
      .Gt("max_extension_px", max_extension_px, 0)
      .Gt("line_sigma_px", line_sigma_px, 0)
      .Ge("min_significance", min_significance, 0)
      .Gt("max_residual_px", max_residual_px, 0);
  if (!check.ok()) return check.status();
  if (!(min_extension_px < max_extension_px)) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "base_triangulation.max_extension_px: must be greater than min_extension_px (%g), got %g",
                  min_extension_px, max_extension_px);
    return Error{text};
  }
  return Status::Ok();
}

BaseTriangulator::BaseTriangulator(const BaseTriangulationOptions& options,
                                   const CameraIntrinsics& intrinsics)
    : options_(options), intrinsics_(intrinsics) {
  if (!options_.Check().ok()) std::abort();
}

bool BaseTriangulator::Triangulate(const LineSegment& a, const Eigen::Isometry3d& world_from_a,
                                   const LineSegment& b, const Eigen::Isometry3d& world_from_b,
                                   Eigen::Vector2d* base, double* relative_sigma) const {
  const Eigen::Matrix3d K = intrinsics_.K();
  auto plane_normal = [&K](const LineSegment& s, const Eigen::Isometry3d& pose) {
    const Eigen::Vector3d top(s.top.x(), s.top.y(), 1.0), bottom(s.bottom.x(), s.bottom.y(), 1.0);
    const Eigen::Vector3d n = pose.linear() * (K.transpose() * top.cross(bottom));
    return Eigen::Vector3d(n / n.norm());
  };
  const Eigen::Vector3d na = plane_normal(a, world_from_a), nb = plane_normal(b, world_from_b);
  if (!na.allFinite() || !nb.allFinite()) return false;
  const Eigen::Vector3d ca = world_from_a.translation(), cb = world_from_b.translation();
  Eigen::Matrix2d A;
  A << na.x(), na.y(), nb.x(), nb.y();
  const double ha = std::hypot(na.x(), na.y()), hb = std::hypot(nb.x(), nb.y());
  if (ha < 1e-6 || hb < 1e-6) return false;
  // |det| / (|a_xy| |b_xy|) = sin of the angle between the planes' traces.
  const double sin_angle = std::abs(A.determinant()) / (ha * hb);
  if (sin_angle < std::sin(options_.min_bearing_change_deg * kPi / 180.0)) return false;
  const Eigen::Vector2d rhs(na.head<2>().dot(ca.head<2>()) + na.z() * ca.z(),
                            nb.head<2>().dot(cb.head<2>()) + nb.z() * cb.z());
  const Eigen::Vector2d p = A.inverse() * rhs;
  // In front of both cameras.
  const Eigen::Vector3d floor_point(p.x(), p.y(), 0.0);
  if (!((world_from_a.inverse() * floor_point).z() > 0.05) ||
      !((world_from_b.inverse() * floor_point).z() > 0.05)) {
    return false;
  }
  *base = p;
  // One view's bearing is known to line_sigma_px / f; the depth from two
  // to sqrt(2) times that over the angle between them, relatively.
  if (relative_sigma != nullptr) {
    *relative_sigma = std::sqrt(2.0) * options_.line_sigma_px / intrinsics_.fx / sin_angle;
  }
  return true;
}

bool BaseTriangulator::Consistent(const Eigen::Vector2d& base, const State& st) const {
  // The views in between must see the same vertical line: a tracker that
  // changed lines between the two ends (a jump of a few pixels) gives a
  // large bearing change, hence an estimate that passes the angle test.
  for (size_t j = 1; j < st.views.size(); ++j) {
    const View& view = st.views[j];
    const Eigen::Isometry3d cam = view.pose.inverse();
    const Eigen::Vector3d a = cam * Eigen::Vector3d(base.x(), base.y(), 0.0);
    const Eigen::Vector3d b = cam * Eigen::Vector3d(base.x(), base.y(), 1.0);
    if (!(a.z() > 0.05) || !(b.z() > 0.05)) return false;
    const Eigen::Vector2d pa(intrinsics_.fx * a.x() / a.z() + intrinsics_.cx,
                             intrinsics_.fy * a.y() / a.z() + intrinsics_.cy);
    const Eigen::Vector2d pb(intrinsics_.fx * b.x() / b.z() + intrinsics_.cx,
                             intrinsics_.fy * b.y() / b.z() + intrinsics_.cy);
    const Eigen::Vector2d d = pb - pa;
    if (d.norm() < 1e-9) return false;
    const Eigen::Vector2d normal = Eigen::Vector2d(-d.y(), d.x()) / d.norm();
    const Eigen::Vector2d mid = 0.5 * (view.line.top + view.line.bottom);
    if (std::abs(normal.dot(mid - pa)) > options_.max_residual_px) return false;
  }
  return true;
}

std::vector<Track> BaseTriangulator::Update(const std::vector<Track>& tracks,
                                            const Eigen::Isometry3d& world_from_camera) {
  std::vector<Track> out = tracks;
  if (!options_.enabled) return out;
  std::unordered_map<int, State> next;
  next.reserve(tracks.size());
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  const size_t k = static_cast<size_t>(options_.baseline_frames);
  for (Track& t : out) {
    State st;
    auto it = state_.find(t.id);
    if (it != state_.end()) st = std::move(it->second);
    // views: the last k frames before this one; the oldest is k frames back.
    Eigen::Vector2d base;
    double sigma = 0.0;
    if (st.views.size() == k &&
        Triangulate(st.views.front().line, st.views.front().pose, t.line, world_from_camera, &base,
                    &sigma) &&
        Consistent(base, st)) {
      st.bases.push_back(base);
      st.sigmas.push_back(sigma);
      while (st.bases.size() > static_cast<size_t>(options_.median_frames)) {
        st.bases.pop_front();
        st.sigmas.pop_front();
      }
    }
    st.views.push_back(View{t.line, world_from_camera});
    while (st.views.size() > k) st.views.pop_front();
    if (!st.bases.empty()) {
      std::vector<double> xs, ys;
      for (const Eigen::Vector2d& b : st.bases) {
        xs.push_back(b.x());
        ys.push_back(b.y());
      }
      const Eigen::Vector3d floor_point(MedianOf(&xs), MedianOf(&ys), 0.0);
      std::vector<double> sigmas(st.sigmas.begin(), st.sigmas.end());
      const double sigma_rel = MedianOf(&sigmas);
      const Eigen::Vector3d c = camera_from_world * floor_point;
      const Eigen::Vector2d d = t.line.bottom - t.line.top;
      if (c.z() > 0.05 && d.y() > 1e-6) {
        const double v = intrinsics_.fy * c.y() / c.z() + intrinsics_.cy;
        const double extension = v - t.line.bottom.y();
        // The base row's uncertainty: v - cy scales with 1 / depth.
        const double row_sigma = std::abs(v - intrinsics_.cy) * sigma_rel;
        if (extension >= options_.min_extension_px && extension <= options_.max_extension_px &&
            extension >= options_.min_significance * row_sigma) {
          const double v_end = std::min(v, intrinsics_.height - 0.5);
          t.line.bottom = t.line.top + d * ((v_end - t.line.top.y()) / d.y());
        }
      }
    }
    next[t.id] = std::move(st);
  }
  state_.swap(next);
  return out;
}

}  // namespace monofrontier::detector
