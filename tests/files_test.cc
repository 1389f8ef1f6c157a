#include "core/files.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/test_util.h"

// Suite names start with "Files" or "WriteFile" so that one gtest filter
// (Files*:WriteFile*) selects every test of core/files.h.

namespace monofrontier {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Every directory entry under `dir` (recursively) whose name contains ".tmp.".
std::vector<std::string> TempLeftovers(const std::string& dir) {
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) {
      found.push_back(entry.path().string());
    }
  }
  return found;
}

// ----------------------------------------------------------- WriteFileAtomic

TEST(WriteFileAtomic, WritesTheBytes) {
  TempDir dir;
  const std::string path = dir.File("out.bin");
  const std::string bytes("a\0b\xff\n\r\nend", 10);  // embedded NUL, high byte, CRLF
  ASSERT_TRUE(WriteFileAtomic(path, bytes).ok());
  EXPECT_EQ(Slurp(path), bytes);
  EXPECT_TRUE(TempLeftovers(dir.path()).empty());
}

TEST(WriteFileAtomic, WritesEmptyFile) {
  TempDir dir;
  const std::string path = dir.File("empty.txt");
  ASSERT_TRUE(WriteFileAtomic(path, "").ok());
  ASSERT_TRUE(fs::is_regular_file(path));
  EXPECT_EQ(fs::file_size(path), 0u);
  EXPECT_TRUE(TempLeftovers(dir.path()).empty());
}

TEST(WriteFileAtomic, CreatesParentDirectories) {
  TempDir dir;
  const std::string path = dir.File("a/b/c/out.txt");
  ASSERT_TRUE(WriteFileAtomic(path, "hello").ok());
  EXPECT_TRUE(fs::is_directory(dir.File("a/b/c")));
  EXPECT_EQ(Slurp(path), "hello");
  EXPECT_TRUE(TempLeftovers(dir.path()).empty());
}

TEST(WriteFileAtomic, OverwritesByRenameNotInPlace) {
  TempDir dir;
  const std::string path = dir.File("out.txt");
  ASSERT_TRUE(WriteFileAtomic(path, "the old, longer content").ok());
  // A reader that opened the old file keeps seeing the complete old content:
  // the new file replaced the directory entry (rename), it did not truncate
  // and rewrite the old inode.
  std::ifstream old_reader(path, std::ios::binary);
  ASSERT_TRUE(old_reader.good());
  ASSERT_TRUE(WriteFileAtomic(path, "new").ok());
  EXPECT_EQ(Slurp(path), "new");
  const std::string seen_by_old_reader((std::istreambuf_iterator<char>(old_reader)),
                                       std::istreambuf_iterator<char>());
  EXPECT_EQ(seen_by_old_reader, "the old, longer content");
  EXPECT_TRUE(TempLeftovers(dir.path()).empty());
}

TEST(WriteFileAtomic, FailsWhenParentIsARegularFile) {
  TempDir dir;
  const std::string blocker = dir.File("file.txt");
  ASSERT_TRUE(WriteFileAtomic(blocker, "x").ok());
  const std::string path = blocker + "/child.bin";
  const Status status = WriteFileAtomic(path, "abc");
  ASSERT_FALSE(status.ok());
  const std::string& message = status.error().message;
  EXPECT_EQ(message.rfind("cannot ", 0), 0u) << message;
  // The message names the directory it could not create (the parent).
  EXPECT_EQ(message, "cannot create directory " + blocker + ": Not a directory");
  EXPECT_EQ(Slurp(blocker), "x");  // untouched
  EXPECT_TRUE(TempLeftovers(dir.path()).empty());
}

TEST(WriteFileAtomic, FailsWhenTargetIsADirectory) {
  TempDir dir;
  const std::string path = dir.File("subdir");
  fs::create_directories(path);
  const Status status = WriteFileAtomic(path, "abc");
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message, "cannot write " + path + ": Is a directory");
  EXPECT_TRUE(fs::is_directory(path));
  EXPECT_TRUE(TempLeftovers(dir.path()).empty());  // the temporary was removed
}

// ----------------------------------------------------------------- ReadFile

TEST(FilesReadFile, ReadsWhatWasWritten) {
  TempDir dir;
  const std::string path = dir.File("data.bin");
  const std::string bytes("\0\x01\x02zz", 5);
  ASSERT_TRUE(WriteFileAtomic(path, bytes).ok());
  const Result<std::string> read = ReadFile(path);
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(*read, bytes);
}

TEST(FilesReadFile, EmptyFileGivesEmptyString) {
  TempDir dir;
  const std::string path = dir.File("empty");
  ASSERT_TRUE(WriteFileAtomic(path, "").ok());
  const Result<std::string> read = ReadFile(path);
  ASSERT_TRUE(read.ok());
  EXPECT_EQ(*read, "");
}

TEST(FilesReadFile, MissingFileMessage) {
  TempDir dir;
  const std::string path = dir.File("missing.yaml");
  const Result<std::string> read = ReadFile(path);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.error().message, "cannot read " + path + ": No such file or directory");
}

// BUG (core/files.cc, ReadFile, lines 61-67; the stream state after line 65
// is never checked): a directory opens fine as an
// std::ifstream on Linux, `ss << in.rdbuf()` then fails silently (EISDIR)
// and ReadFile returns ok() with an empty string. Expected an error naming
// the path, e.g. "cannot read <dir>: Is a directory"; actual: ok, "".
TEST(FilesReadFile, DirectoryIsAnError) {
  TempDir dir;
  const Result<std::string> read = ReadFile(dir.path());
  ASSERT_FALSE(read.ok()) << "returned ok with " << read->size() << " bytes";
  EXPECT_EQ(read.error().message, "cannot read " + dir.path() + ": Is a directory");
}

// ----------------------------------------------------------------- MakeDirs

TEST(FilesMakeDirs, CreatesNestedAndAcceptsExisting) {
  TempDir dir;
  const std::string nested = dir.File("x/y/z");
  ASSERT_TRUE(MakeDirs(nested).ok());
  EXPECT_TRUE(fs::is_directory(nested));
  EXPECT_TRUE(MakeDirs(nested).ok());  // already there
  EXPECT_TRUE(MakeDirs("").ok());      // nothing to do
}

// --------------------------------------------------------- WriteImageAtomic

TEST(FilesWriteImageAtomic, Png16BitRoundTripsExactly) {
  TempDir dir;
  const std::string path = dir.File("depth/frame.png");
  cv::Mat depth(37, 53, CV_16UC1);
  cv::randu(depth, cv::Scalar(0), cv::Scalar(65536));
  depth.at<uint16_t>(0, 0) = 0;
  depth.at<uint16_t>(0, 1) = 65535;
  depth.at<uint16_t>(36, 52) = 256;  // would alias 0/1 if truncated to 8 bits
  ASSERT_TRUE(WriteImageAtomic(path, depth).ok());
  const cv::Mat back = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(back.empty());
  ASSERT_EQ(back.type(), CV_16UC1);
  ASSERT_EQ(back.size(), depth.size());
  EXPECT_EQ(cv::norm(back, depth, cv::NORM_INF), 0.0);  // lossless
  EXPECT_TRUE(TempLeftovers(dir.path()).empty());
}

TEST(FilesWriteImageAtomic, OnePixelPng) {
  TempDir dir;
  const std::string path = dir.File("one.png");
  const cv::Mat one(1, 1, CV_16UC1, cv::Scalar(12345));
  ASSERT_TRUE(WriteImageAtomic(path, one).ok());
  const cv::Mat back = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(back.at<uint16_t>(0, 0), 12345);
}

TEST(FilesWriteImageAtomic, NoExtensionWritesPng) {
  TempDir dir;
  const std::string path = dir.File("noext");
  const cv::Mat image(4, 5, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(WriteImageAtomic(path, image).ok());
  EXPECT_EQ(Slurp(path).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(FilesWriteImageAtomic, UnsupportedExtensionFails) {
  TempDir dir;
  const std::string path = dir.File("image.xyz");
  const Status status = WriteImageAtomic(path, cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)));
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message.rfind("cannot encode " + path, 0), 0u)
      << status.error().message;
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(TempLeftovers(dir.path()).empty());
}

// BUG (core/files.cc, WriteImageAtomic, lines 52-57): OpenCV 4.6's
// cv::imencode throws (rather than returning false) for an unknown
// extension, so the intended message "cannot encode <path> (unsupported
// extension '.xyz')" is never produced. Actual message:
// "cannot encode <path>: OpenCV(4.6.0) ./modules/imgcodecs/src/loadsave.cpp:983:
// error: (-2:Unspecified error) could not find encoder for the specified
// extension in function 'imencode'\n" — a library source path and a
// trailing newline in a user-facing error.
TEST(FilesWriteImageAtomic, UnsupportedExtensionMessage) {
  TempDir dir;
  const std::string path = dir.File("image.xyz");
  const Status status = WriteImageAtomic(path, cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)));
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message, "cannot encode " + path + " (unsupported extension '.xyz')");
}

TEST(FilesWriteImageAtomic, EmptyImageFails) {
  TempDir dir;
  const std::string path = dir.File("empty.png");
  const Status status = WriteImageAtomic(path, cv::Mat());
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message.rfind("cannot encode " + path + ": ", 0), 0u)
      << status.error().message;
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace monofrontier
