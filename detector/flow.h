#pragma once

// Dense optical flow inside a region of interest (DESIGN §2.2). The paper used
// LDOF (Brox & Malik), not available as a library; DIS is the fast default,
// DeepFlow and DualTVL1 (contrib optflow) the accurate, paper-like mode.

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "core/status.h"

namespace monofrontier::detector {

struct FlowOptions {
  enum class Method {
    kDis,        // cv::DISOpticalFlow — default, ~0.2 ms for a 49×233 line patch
    kDeepFlow,   // cv::optflow::createOptFlow_DeepFlow, ~47 ms for that patch
    kDualTvl1,   // cv::optflow::DualTVL1OpticalFlow, ~110 ms for that patch
    kFarneback,  // cv::FarnebackOpticalFlow, ~7-9 ms for that patch
  };
  Method method = Method::kDis;
  // DIS preset (cv::DISOpticalFlow::PRESET_*): 0 ultrafast, 1 fast, 2 medium;
  // default 0. Measured on a 49×233 line patch at full resolution (one
  // core, loaded machine): ultrafast 0.17 ms, fast 0.46 ms, medium 1.5 ms.
  int dis_preset = 0;
  // DIS variational refinement iterations at each scale; -1 = the preset's
  // (0 for ultrafast, 5 for fast and medium). Default -1. >= -1.
  int dis_refinement_iterations = -1;
  // Finest pyramid level DIS estimates at (0 = the crop's full resolution,
  // its patches 8 px), counted on the full-resolution crop; -1 = the
  // preset's (2 for ultrafast: 8-px patches on a quarter-resolution image,
  // 32 px at full resolution, which smooths the flow of the background
  // 10-22 px beside an edge into the edge's own: the parallax cue's per-step
  // AUC was 0.47 on the training runs with it, 0.55 at level 1 and 0.72 at
  // level 0). Default 0 (chosen on the train suite). -1..4.
  int dis_finest_scale = 0;
  // When the finest level is >= 1: run DIS on 2× area-downsampled crops with
  // its finest pyramid level one lower (the same effective resolution) and
  // upsample the flow back; default true. Measured on a textured patch with a dark bar
  // moving 1.3 px/frame: median error <= 0.05 px against up to 0.24 px for
  // full-resolution ultrafast, at about its cost (the two resizes offset the
  // smaller pyramid) and half the cost of one refinement iteration.
  bool dis_half_resolution = true;
  // Context added around the roi on every side before computing the flow and
  // cut off afterwards (flow is poor near a crop border), pixels; default 16.
  // >= 0. Clipped to the image.
  int margin_px = 16;

  // The message names the field, e.g. "flow.dis_preset: must be 0
  // (ultrafast), 1 (fast) or 2 (medium), got 3".
  Status Check() const;
};

// Parses "dis", "deepflow", "dualtvl1", "farneback".
Result<FlowOptions::Method> ParseFlowMethod(const std::string& name);
const char* FlowMethodName(FlowOptions::Method method);

// Not thread-safe: one estimator per thread. Movable, not copyable.
class FlowEstimator {
 public:
  static Result<FlowEstimator> Create(const FlowOptions& options);

  FlowEstimator(FlowEstimator&&) noexcept;
  FlowEstimator& operator=(FlowEstimator&&) noexcept;
  ~FlowEstimator();

  // Dense flow prev_gray -> gray for the pixels of `roi`: (*flow)(y, x) is the
  // displacement, pixels, of prev_gray pixel (roi.x + x, roi.y + y).
  // `flow` becomes CV_32FC2 of roi.size(). Both images CV_8UC1 of one size;
  // `roi` non-empty and inside the image. Errors name the bad argument.
  Status Compute(const cv::Mat& prev_gray, const cv::Mat& gray, const cv::Rect& roi, cv::Mat* flow);

  const FlowOptions& options() const;

  // Dense flow computed elsewhere (another estimator, a GPU, or ground truth
  // in an evaluation), CV_32FC2 of the image size, previous -> current as
  // Compute() defines it; non-finite vectors mean "unknown". While set,
  // Compute() crops it instead of estimating. An empty Mat clears it.
  // Errors: not CV_32FC2.
  Status SetExternalFlow(const cv::Mat& full_flow);

 private:
  struct Impl;
  explicit FlowEstimator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace monofrontier::detector
