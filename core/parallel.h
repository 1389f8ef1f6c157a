#pragma once

// Items of a batch handed to a fixed number of worker threads, each with its
// own state (e.g. a GL context): the pattern of `dataset` and `suite`. Items
// are taken in index order; the first error stops the batch (items already
// started finish) and is returned.

#include <cstddef>
#include <functional>

#include "core/status.h"

namespace monofrontier {

// `init(worker)` runs once on each worker thread before its first item;
// `work(worker, item)` for each item in [0, items). jobs >= 1; with one
// worker everything runs on the calling thread; no items: nothing runs
// (not even init). Exceptions thrown by init or work become the error.
Status ForEachParallel(size_t items, int jobs, const std::function<Status(int worker)>& init,
                       const std::function<Status(int worker, size_t item)>& work);

// OpenCV's own thread count set for the guard's lifetime and restored after
// (n <= 0: left as it is). OpenCV's threads make some results depend on the
// host's core count (DIS optical flow splits the image into one stripe per
// thread), so every command that must give the same output on every host
// runs OpenCV with one thread and parallelises itself.
class ScopedOpenCvThreads {
 public:
  explicit ScopedOpenCvThreads(int n);
  ~ScopedOpenCvThreads();
  ScopedOpenCvThreads(const ScopedOpenCvThreads&) = delete;
  ScopedOpenCvThreads& operator=(const ScopedOpenCvThreads&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace monofrontier
