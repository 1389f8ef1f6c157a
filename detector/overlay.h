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

// Tints `image` (CV_8UC3 BGR) blue by the floor segmenter's P(floor)
// (`p_floor`: CV_32FC1 of the image's size, values in [0, 1]): a pixel
// becomes (1 − a·P)·pixel + a·P·blue, a = `strength` in [0, 1]. Shows what
// the segmenter believes, as `monofrontier detect --show-floor` draws it.
// Returns false (image untouched) when `p_floor` has another size or type.
bool DrawFloor(cv::Mat* image, const cv::Mat& p_floor, double strength = 0.6);

}  // namespace monofrontier::detector
