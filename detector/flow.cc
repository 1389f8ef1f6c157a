#include "detector/flow.h"

#include <algorithm>
#include <utility>

#include <opencv2/imgproc.hpp>
#include <opencv2/optflow.hpp>
#include <opencv2/video/tracking.hpp>

namespace monofrontier::detector {
namespace {

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

std::string RectText(const cv::Rect& r) {
  return "(x " + std::to_string(r.x) + ", y " + std::to_string(r.y) + ", " +
         std::to_string(r.width) + "x" + std::to_string(r.height) + ")";
}

// DIS refuses crops with both sides below its largest patch size (12).
constexpr int kMinCropSide = 16;

// Grows `r` to at least `min_side` on each axis, centred, inside `bounds`.
cv::Rect GrowTo(cv::Rect r, int min_side, const cv::Rect& bounds) {
  for (int axis = 0; axis < 2; ++axis) {
    int& pos = axis == 0 ? r.x : r.y;
    int& len = axis == 0 ? r.width : r.height;
    const int lo = axis == 0 ? bounds.x : bounds.y;
    const int hi = lo + (axis == 0 ? bounds.width : bounds.height);
    if (len >= min_side) continue;
    const int want = std::min(min_side, hi - lo);
    pos = std::clamp(pos - (want - len) / 2, lo, hi - want);
    len = want;
  }
  return r;
}

}  // namespace

Status FlowOptions::Check() const {
  if (method != Method::kDis && method != Method::kDeepFlow && method != Method::kDualTvl1 &&
      method != Method::kFarneback) {
    return Error{"flow.method: unknown value " + std::to_string(static_cast<int>(method))};
  }
  if (dis_preset < 0 || dis_preset > 2) {
    return Error{"flow.dis_preset: must be 0 (ultrafast), 1 (fast) or 2 (medium), got " +
                 std::to_string(dis_preset)};
  }
  if (dis_refinement_iterations < -1) {
    return Error{"flow.dis_refinement_iterations: must be >= -1 (-1: the preset's), got " +
                 std::to_string(dis_refinement_iterations)};
  }
  if (dis_finest_scale < -1 || dis_finest_scale > 4) {
    return Error{"flow.dis_finest_scale: must be within -1..4 (-1: the preset's), got " +
                 std::to_string(dis_finest_scale)};
  }
  if (margin_px < 0) {
    return Error{"flow.margin_px: must be >= 0, got " + std::to_string(margin_px)};
  }
  return Status::Ok();
}

Result<FlowOptions::Method> ParseFlowMethod(const std::string& name) {
  if (name == "dis") return FlowOptions::Method::kDis;
  if (name == "deepflow") return FlowOptions::Method::kDeepFlow;
  if (name == "dualtvl1") return FlowOptions::Method::kDualTvl1;
  if (name == "farneback") return FlowOptions::Method::kFarneback;
  return Error{"unknown flow method '" + name +
               "'; expected one of: dis, deepflow, dualtvl1, farneback"};
}

const char* FlowMethodName(FlowOptions::Method method) {
  switch (method) {
    case FlowOptions::Method::kDis:
      return "dis";
    case FlowOptions::Method::kDeepFlow:
      return "deepflow";
    case FlowOptions::Method::kDualTvl1:
      return "dualtvl1";
    case FlowOptions::Method::kFarneback:
      return "farneback";
  }
  return "unknown";
}

struct FlowEstimator::Impl {
  FlowOptions options;
  // Kept for all methods but DIS (see Compute()).
  cv::Ptr<cv::DenseOpticalFlow> algorithm;
  cv::Mat crop_flow;
  cv::Mat external;  // SetExternalFlow(), empty when unset
};

Result<FlowEstimator> FlowEstimator::Create(const FlowOptions& options) {
  MF_RETURN_IF_ERROR(options.Check());
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  switch (options.method) {
    case FlowOptions::Method::kDis:
      break;
    case FlowOptions::Method::kDeepFlow:
      impl->algorithm = cv::optflow::createOptFlow_DeepFlow();
      break;
    case FlowOptions::Method::kDualTvl1:
      impl->algorithm = cv::optflow::DualTVL1OpticalFlow::create();
      break;
    case FlowOptions::Method::kFarneback:
      impl->algorithm = cv::FarnebackOpticalFlow::create();
      break;
  }
  return FlowEstimator(std::move(impl));
}

FlowEstimator::FlowEstimator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FlowEstimator::FlowEstimator(FlowEstimator&&) noexcept = default;
FlowEstimator& FlowEstimator::operator=(FlowEstimator&&) noexcept = default;
FlowEstimator::~FlowEstimator() = default;

Status FlowEstimator::SetExternalFlow(const cv::Mat& full_flow) {
  if (!full_flow.empty() && full_flow.type() != CV_32FC2) {
    return Error{"flow: an external flow must be CV_32FC2, got " +
                 cv::typeToString(full_flow.type())};
  }
  impl_->external = full_flow;
  return Status::Ok();
}

const FlowOptions& FlowEstimator::options() const { return impl_->options; }

Status FlowEstimator::Compute(const cv::Mat& prev_gray, const cv::Mat& gray, const cv::Rect& roi,
                              cv::Mat* flow) {
  if (flow == nullptr) return Error{"flow: output pointer is null"};
  if (prev_gray.empty() || gray.empty()) return Error{"flow: an input image is empty"};
  if (prev_gray.type() != CV_8UC1 || gray.type() != CV_8UC1) {
    return Error{"flow: images must be CV_8UC1, got " + cv::typeToString(prev_gray.type()) +
                 " and " + cv::typeToString(gray.type())};
  }
  if (prev_gray.size() != gray.size()) {
    return Error{"flow: image sizes differ: " + SizeText(prev_gray) + " and " + SizeText(gray)};
  }
  const cv::Rect bounds(0, 0, gray.cols, gray.rows);
  if (roi.empty() || (roi & bounds) != roi) {
    return Error{"flow: roi " + RectText(roi) + " is empty or not inside the " + SizeText(gray) +
                 " image"};
  }
  if (std::max(gray.cols, gray.rows) < kMinCropSide) {
    return Error{"flow: image " + SizeText(gray) + " is too small (needs a side >= " +
                 std::to_string(kMinCropSide) + ")"};
  }
  if (!impl_->external.empty()) {
    if (impl_->external.size() != gray.size()) {
      return Error{"flow: the external flow is " + SizeText(impl_->external) + ", the images " +
                   SizeText(gray)};
    }
    impl_->external(roi).copyTo(*flow);
    return Status::Ok();
  }
  const int m = impl_->options.margin_px;
  cv::Rect crop = cv::Rect(roi.x - m, roi.y - m, roi.width + 2 * m, roi.height + 2 * m) & bounds;
  crop = GrowTo(crop, kMinCropSide, bounds);

  // Continuous copies: DIS indexes its inputs as packed rows.
  const cv::Mat a = prev_gray(crop).clone();
  const cv::Mat b = gray(crop).clone();
  cv::Mat& full = impl_->crop_flow;
  full.release();
  if (impl_->options.method == FlowOptions::Method::kDis) {
    // OpenCV 4.6's DIS corrupts memory when one instance sees a new input
    // size after two calls at another (crash reproduced with 112x300 then
    // 640x480), and crop sizes change per line. A fresh instance costs
    // nothing measurable next to the flow itself.
    const FlowOptions& o = impl_->options;
    cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(o.dis_preset);
    if (o.dis_refinement_iterations >= 0) {
      dis->setVariationalRefinementIterations(o.dis_refinement_iterations);
    }
    const int finest = o.dis_finest_scale >= 0 ? o.dis_finest_scale : dis->getFinestScale();
    dis->setFinestScale(finest);
    const cv::Size half((a.cols + 1) / 2, (a.rows + 1) / 2);
    if (o.dis_half_resolution && finest >= 1 &&
        std::max(half.width, half.height) >= kMinCropSide) {
      dis->setFinestScale(finest - 1);
      cv::Mat a_half, b_half, flow_half;
      cv::resize(a, a_half, half, 0, 0, cv::INTER_AREA);
      cv::resize(b, b_half, half, 0, 0, cv::INTER_AREA);
      dis->calc(a_half, b_half, flow_half);
      // resize() keeps pixel centres aligned; displacements scale with the size.
      cv::resize(flow_half, full, a.size(), 0, 0, cv::INTER_LINEAR);
      const cv::Scalar scale(static_cast<double>(a.cols) / half.width,
                             static_cast<double>(a.rows) / half.height);
      cv::multiply(full, scale, full);
    } else {
      dis->calc(a, b, full);
    }
  } else {
    impl_->algorithm->calc(a, b, full);
  }
  MF_CHECK(full.type() == CV_32FC2 && full.size() == crop.size());
  full(cv::Rect(roi.x - crop.x, roi.y - crop.y, roi.width, roi.height)).copyTo(*flow);
  return Status::Ok();
}

}  // namespace monofrontier::detector
