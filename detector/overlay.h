#pragma once

// The detector's tracks drawn on an image (the paper's Fig. 4c): frontier
// tracks green, non-frontier brown, each labelled "<id> <P(frontier)>".
// Used by `monofrontier detect` and the harness's overlay frames.

#include <vector>

#include <opencv2/core.hpp>

#include "detector/detector.h"

namespace monofrontier::detector {

// `image`: CV_8UC3 BGR. `thickness`: line width in pixels (>= 1);
// `font_scale`: OpenCV Hershey scale of the labels.
void DrawTracks(cv::Mat* image, const std::vector<TrackState>& tracks, int thickness = 3,
                double font_scale = 0.4);

}  // namespace monofrontier::detector
