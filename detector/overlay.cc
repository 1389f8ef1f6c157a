#include "detector/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace monofrontier::detector {

void DrawTracks(cv::Mat* image, const std::vector<TrackState>& tracks, int thickness,
                double font_scale) {
  auto pixel = [](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
  };
  for (const TrackState& t : tracks) {
    const cv::Scalar colour = t.frontier ? cv::Scalar(40, 200, 40) : cv::Scalar(30, 80, 140);
    cv::line(*image, pixel(t.line.bottom), pixel(t.line.top), colour, thickness, cv::LINE_AA);
    char text[32];
    std::snprintf(text, sizeof(text), "%d %.2f", t.id, t.p_frontier);
    cv::putText(*image, text, pixel(t.line.top) + cv::Point(4, static_cast<int>(35 * font_scale)),
                cv::FONT_HERSHEY_SIMPLEX, font_scale, colour, thickness > 3 ? 2 : 1, cv::LINE_AA);
  }
}

bool DrawFloor(cv::Mat* image, const cv::Mat& p_floor, double strength) {
  if (image == nullptr || image->type() != CV_8UC3 || p_floor.type() != CV_32FC1 ||
      p_floor.size() != image->size()) {
    return false;
  }
  const float a = static_cast<float>(std::clamp(strength, 0.0, 1.0));
  for (int y = 0; y < image->rows; ++y) {
    cv::Vec3b* row = image->ptr<cv::Vec3b>(y);
    const float* p = p_floor.ptr<float>(y);
    for (int x = 0; x < image->cols; ++x) {
      const float w = a * std::clamp(p[x], 0.0f, 1.0f);
      const cv::Vec3f blue(255.0f, 60.0f, 0.0f);
      for (int c = 0; c < 3; ++c) {
        row[x][c] = cv::saturate_cast<uchar>((1.0f - w) * row[x][c] + w * blue[c]);
      }
    }
  }
  return true;
}

}  // namespace monofrontier::detector
