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

// The size limit of ReadFile when the caller gives none (DESIGN §8.3).
constexpr size_t kDefaultMaxFileBytes = size_t{64} << 20;  // 64 MiB

// Reads a whole file of at most `max_bytes`: the one reader of every file the
// project reads (worlds, scenarios, suites, models, datasets, results), so no
// input (`/dev/zero`, a 200 MB file) grows memory past the limit. A regular
// file is refused by its size before any byte is read; streams are read in
// 64 KiB pieces and refused once they pass the limit. Errors name the path:
// "cannot read <path>: <system reason>", "<path>: file too large (more than
// <max_bytes> bytes)".
Result<std::string> ReadFile(const std::string& path, size_t max_bytes = kDefaultMaxFileBytes);

// The image-size limit of ReadImageFile when the caller gives none: 2^26
// pixels (8192 x 8192), below OpenCV's own CV_IO_MAX_IMAGE_PIXELS (2^30).
constexpr long long kDefaultMaxImagePixels = 1LL << 26;

// Width and height from a PNG or JPEG header without decoding the image;
// {0, 0} when the file cannot be opened or is neither (other formats are
// left to OpenCV, which still enforces its own limit).
struct ImageHeader {
  int width = 0;
  int height = 0;
};
ImageHeader ReadImageHeader(const std::string& path);

// cv::imread that never throws and never decodes more than `max_pixels`
// pixels: the header's size is checked first. Errors: "<path>: image of
// <w> x <h> pixels is too large (at most <max_pixels> pixels)", "cannot read
// image <path> (missing or not an image)", "<path>: cannot decode: <reason>".
Result<cv::Mat> ReadImageFile(const std::string& path, int flags,
                              long long max_pixels = kDefaultMaxImagePixels);

// The rule every name that becomes part of an output path follows (scenario,
// suite and run names): no separator, no "..", never absolute.
constexpr const char* kFileNameRule =
    "must be a non-empty name of letters, digits, '.', '_' or '-' (not '.' or '..')";
// True when `name` follows kFileNameRule.
bool IsSafeFileName(const std::string& name);
// True when `name` is one or more '/'-separated names that each follow
// kFileNameRule ("ci/door_a0_d2_s1"; not "../x", "/x", "a//b", "a/").
bool IsSafeRelativeName(const std::string& name);
// `out` / `relative`, where `relative` is one or more '/'-separated names that
// each follow kFileNameRule, so the result always lies inside `out`. Error:
// "output name '<relative>': <kFileNameRule>".
Result<std::string> OutputPath(const std::string& out, const std::string& relative);

// Creates `dir` and its parents; the error names the directory.
Status MakeDirs(const std::string& dir);

}  // namespace monofrontier
