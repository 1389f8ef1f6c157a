#include "core/files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace monofrontier {
namespace fs = std::filesystem;

Status MakeDirs(const std::string& dir) {
  if (dir.empty()) return Status::Ok();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Error{"cannot create directory " + dir + ": " + ec.message()};
  return Status::Ok();
}

bool IsSafeFileName(const std::string& name) {
  if (name.empty() || name == "." || name == "..") return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

bool IsSafeRelativeName(const std::string& name) {
  size_t start = 0;
  while (true) {
    const size_t slash = name.find('/', start);
    const size_t length = slash == std::string::npos ? std::string::npos : slash - start;
    if (!IsSafeFileName(name.substr(start, length))) return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

Result<std::string> OutputPath(const std::string& out, const std::string& relative) {
  if (!IsSafeRelativeName(relative)) {
    return Error{"output name '" + relative + "': " + kFileNameRule};
  }
  return (fs::path(out) / relative).string();
}

Status WriteFileAtomic(const std::string& path, const std::string& bytes) {
  const fs::path target(path);
  MF_RETURN_IF_ERROR(MakeDirs(target.parent_path().string()));
  // Unique per process and per call: threads writing the same path never
  // share a temporary.
  static std::atomic<uint64_t> counter{0};
  const std::string tmp =
      path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Error{"cannot write " + path + ": " + std::strerror(errno)};
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      return Error{"cannot write " + path + ": disk full or I/O error"};
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::remove(tmp.c_str());
    return Error{"cannot write " + path + ": " + ec.message()};
  }
  return Status::Ok();
}

Status WriteImageAtomic(const std::string& path, const cv::Mat& image) {
  const std::string ext = fs::path(path).extension().string();
  const std::string format = ext.empty() ? ".png" : ext;  // no extension: PNG
  if (!cv::haveImageWriter("image" + format)) {
    return Error{"cannot encode " + path + " (unsupported extension '" + ext + "')"};
  }
  std::vector<uchar> buffer;
  bool ok = false;
  try {
    ok = cv::imencode(format, image, buffer);
  } catch (const cv::Exception& e) {
    return Error{"cannot encode " + path + ": " + e.what()};
  }
  if (!ok) return Error{"cannot encode " + path + " (unsupported extension '" + ext + "')"};
  return WriteFileAtomic(path, std::string(buffer.begin(), buffer.end()));
}

Result<std::string> ReadFile(const std::string& path, size_t max_bytes) {
  const auto too_large = [&] {
    return Error{path + ": file too large (more than " + std::to_string(max_bytes) + " bytes)"};
  };
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Error{"cannot read " + path + ": Is a directory"};
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return Error{"cannot read " + path + ": " + std::strerror(errno)};
  struct stat st {};
  if (::fstat(::fileno(file), &st) == 0 && S_ISREG(st.st_mode) &&
      static_cast<unsigned long long>(st.st_size) > max_bytes) {
    std::fclose(file);
    return too_large();
  }
  std::string text;
  std::vector<char> buffer(65536);
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), file)) > 0) {
    if (text.size() + n > max_bytes) {
      std::fclose(file);
      return too_large();
    }
    text.append(buffer.data(), n);
  }
  const bool failed = std::ferror(file) != 0;
  const int saved_errno = errno;
  std::fclose(file);
  if (failed) return Error{"cannot read " + path + ": " + std::strerror(saved_errno)};
  return text;
}

ImageHeader ReadImageHeader(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return {};
  // PNG: the 8-byte signature, then IHDR's big-endian width and height.
  // JPEG: scan the markers up to the first start-of-frame (SOFn).
  std::vector<unsigned char> head(1 << 16);
  const size_t n = std::fread(head.data(), 1, head.size(), file);
  std::fclose(file);
  const auto be16 = [&](size_t i) { return (head[i] << 8) | head[i + 1]; };
  const auto be32 = [&](size_t i) {
    return (static_cast<uint32_t>(head[i]) << 24) | (head[i + 1] << 16) | (head[i + 2] << 8) |
           head[i + 3];
  };
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  ImageHeader header;
  if (n >= 24 && std::memcmp(head.data(), kPng, 8) == 0) {
    const uint32_t w = be32(16), h = be32(20);
    header.width = static_cast<int>(std::min<uint32_t>(w, 1u << 30));
    header.height = static_cast<int>(std::min<uint32_t>(h, 1u << 30));
    return header;
  }
  if (n >= 4 && head[0] == 0xff && head[1] == 0xd8) {
    size_t i = 2;
    while (i + 9 < n) {
      if (head[i] != 0xff) break;
      const int marker = head[i + 1];
      if (marker == 0xff) {  // fill byte
        ++i;
        continue;
      }
      const bool sof = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 &&
                       marker != 0xcc;
      if (sof) {
        header.height = be16(i + 5);
        header.width = be16(i + 7);
        return header;
      }
      i += 2 + static_cast<size_t>(be16(i + 2));
    }
  }
  return header;  // not PNG/JPEG, or no frame header in the first 64 KiB
}

Result<cv::Mat> ReadImageFile(const std::string& path, int flags, long long max_pixels) {
  const ImageHeader header = ReadImageHeader(path);
  const long long pixels = static_cast<long long>(header.width) * header.height;
  if (pixels > max_pixels) {
    return Error{path + ": image of " + std::to_string(header.width) + " x " +
                 std::to_string(header.height) + " pixels is too large (at most " +
                 std::to_string(max_pixels) + " pixels)"};
  }
  cv::Mat image;
  try {
    image = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    return Error{path + ": cannot decode: " + e.what()};
  } catch (const std::bad_alloc&) {
    return Error{path + ": cannot decode: out of memory"};
  }
  if (image.empty()) return Error{"cannot read image " + path + " (missing or not an image)"};
  if (static_cast<long long>(image.cols) * image.rows > max_pixels) {
    return Error{path + ": image of " + std::to_string(image.cols) + " x " +
                 std::to_string(image.rows) + " pixels is too large (at most " +
                 std::to_string(max_pixels) + " pixels)"};
  }
  return image;
}

}  // namespace monofrontier
