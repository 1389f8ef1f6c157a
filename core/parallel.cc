#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <opencv2/core/utility.hpp>

namespace monofrontier {

Status ForEachParallel(size_t items, int jobs, const std::function<Status(int worker)>& init,
                       const std::function<Status(int worker, size_t item)>& work) {
  std::atomic<size_t> next{0};
  std::mutex mutex;
  std::optional<Error> first_error;
  auto fail = [&](const Error& e) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!first_error) first_error = e;
  };
  auto failed = [&]() {
    std::lock_guard<std::mutex> lock(mutex);
    return first_error.has_value();
  };
  // An exception (OpenCV, the file system) becomes the batch's error
  // instead of terminating the program from a worker thread.
  auto guarded = [](const std::function<Status()>& f) -> Status {
    try {
      return f();
    } catch (const std::exception& e) {
      return Error{std::string("unexpected exception: ") + e.what()};
    } catch (...) {
      return Error{"unexpected exception (not a std::exception)"};
    }
  };
  auto run = [&](int worker) {
    const Status s = guarded([&] { return init(worker); });
    if (!s.ok()) return fail(s.error());
    for (size_t i = next++; i < items; i = next++) {
      if (failed()) return;
      const Status w = guarded([&] { return work(worker, i); });
      if (!w.ok()) return fail(w.error());
    }
  };
  if (items == 0) return Status::Ok();
  const int workers = static_cast<int>(std::min<size_t>(std::max(jobs, 1), std::max<size_t>(items, 1)));
  if (workers == 1) {
    run(0);
  } else {
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w) threads.emplace_back(run, w);
    for (std::thread& t : threads) t.join();
  }
  if (first_error) return *first_error;
  return Status::Ok();
}

ScopedOpenCvThreads::ScopedOpenCvThreads(int n) {
  if (n <= 0) return;
  saved_ = cv::getNumThreads();
  cv::setNumThreads(n);
}

ScopedOpenCvThreads::~ScopedOpenCvThreads() {
  if (saved_ >= 0) cv::setNumThreads(saved_);
}

}  // namespace monofrontier
