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

}  // namespace monofrontier
