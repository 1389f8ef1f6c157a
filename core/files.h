#pragma once

// File output that never leaves a half-written file behind: every writer
// writes a temporary file in the same directory, flushes it and renames it
// over the target (rename(2) is atomic on POSIX file systems).

#include <string>

#include <opencv2/core.hpp>

#include "core/status.h"

namespace monofrontier {

// Writes `bytes` to `path` atomically. Creates missing parent directories.
Status WriteFileAtomic(const std::string& path, const std::string& bytes);

// Encodes `image` by the extension of `path` (.png, .jpg, ...) and writes it
// atomically. 16-bit single-channel images are kept 16-bit in PNG.
Status WriteImageAtomic(const std::string& path, const cv::Mat& image);

// Reads a whole file; the error names the path.
Result<std::string> ReadFile(const std::string& path);

// Creates `dir` and its parents; the error names the directory.
Status MakeDirs(const std::string& dir);

}  // namespace monofrontier
