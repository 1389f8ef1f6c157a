#include "core/files.h"

#include <unistd.h>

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

Result<std::string> ReadFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return Error{"cannot read " + path + ": Is a directory"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"cannot read " + path + ": " + std::strerror(errno)};
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Error{"cannot read " + path + ": I/O error"};
  return ss.str();
}

}  // namespace monofrontier
