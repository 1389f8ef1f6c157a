#pragma once

// Small hand-built scenes and image helpers shared by tests.

#include <algorithm>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "worlds/scene_mesh.h"

namespace monofrontier::testing {

// Appends the planar quad a-b-c-d (in order around it) to `batch`; normal
// from the winding, uv = (x, y + z) in metres.
inline void AddQuad(worlds::MeshBatch* batch, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                    const Eigen::Vector3f& c, const Eigen::Vector3f& d) {
  const Eigen::Vector3f n = (b - a).cross(c - a).normalized();
  const uint32_t base = static_cast<uint32_t>(batch->vertices.size());
  for (const Eigen::Vector3f* p : {&a, &b, &c, &d}) {
    worlds::MeshVertex v{};
    for (int k = 0; k < 3; ++k) {
      v.position[k] = (*p)[k];
      v.normal[k] = n[k];
    }
    v.uv[0] = p->x();
    v.uv[1] = p->y() + p->z();
    batch->vertices.push_back(v);
  }
  for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) batch->indices.push_back(base + i);
}

// Component-wise median of a CV_32FC2 flow field, pixels.
inline cv::Point2d MedianFlow(const cv::Mat& flow) {
  std::vector<float> u, v;
  for (int y = 0; y < flow.rows; ++y) {
    for (int x = 0; x < flow.cols; ++x) {
      u.push_back(flow.at<cv::Vec2f>(y, x)[0]);
      v.push_back(flow.at<cv::Vec2f>(y, x)[1]);
    }
  }
  std::nth_element(u.begin(), u.begin() + u.size() / 2, u.end());
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return {u[u.size() / 2], v[v.size() / 2]};
}

}  // namespace monofrontier::testing
