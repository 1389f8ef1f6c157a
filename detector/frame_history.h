#pragma once

// The last N frames' images and camera poses, oldest first: what a look k
// frames back needs (the parallax's baseline, DESIGN §2.5; the harness's
// exact flow over the same baseline). When full, a new frame takes the
// oldest one's buffer, so a stream allocates nothing per frame.

#include <cstddef>
#include <deque>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace monofrontier::detector {

class FrameHistory {
 public:
  // Keeps at most `capacity` frames (0: keeps none).
  explicit FrameHistory(size_t capacity = 0) : capacity_(capacity) {}

  // Appends a copy of `image` and `pose`, dropping the oldest frame when full.
  void Push(const cv::Mat& image, const Eigen::Isometry3d& pose) {
    if (capacity_ == 0) return;
    cv::Mat slot;
    if (images_.size() == capacity_) {
      slot = std::move(images_.front());
      images_.pop_front();
      poses_.pop_front();
    }
    image.copyTo(slot);
    images_.push_back(std::move(slot));
    poses_.push_back(pose);
  }

  // true once `capacity` frames are held: the oldest is then the frame
  // `capacity` pushes before the next one.
  bool full() const { return capacity_ > 0 && images_.size() == capacity_; }
  size_t size() const { return images_.size(); }
  // The oldest frame; requires size() > 0.
  const cv::Mat& oldest_image() const { return images_.front(); }
  const Eigen::Isometry3d& oldest_pose() const { return poses_.front(); }

 private:
  size_t capacity_;
  std::deque<cv::Mat> images_;
  std::deque<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> poses_;
};

}  // namespace monofrontier::detector
