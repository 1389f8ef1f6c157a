#include "detector/overlay.h"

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

}  // namespace monofrontier::detector
