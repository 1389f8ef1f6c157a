// libFuzzer target: the dataset reader. The first byte chooses the file the
// rest of the input becomes (0: calibration.yaml, 1: odometry.txt, 2:
// rgb.txt); the other two are the shipped real-footage files, and the
// folder is opened with DatasetReader::Open, which reads all three.

#include <filesystem>

#include "dataset/dataset.h"
#include "fuzz/fuzz_util.h"

namespace {

const char* const kFiles[] = {"calibration.yaml", "odometry.txt", "rgb.txt"};

std::string Shipped(const char* name) {
  std::FILE* f = std::fopen((std::string(MF_SOURCE_DIR "/tests/data/real/tum_fr1_xyz_24/") + name).c_str(), "rb");
  std::string text;
  if (f == nullptr) return text;
  char buffer[4096];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), f)) > 0) text.append(buffer, n);
  std::fclose(f);
  return text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = monofrontier::fuzz;
  if (size == 0) return 0;
  static const std::string kShipped[3] = {Shipped(kFiles[0]), Shipped(kFiles[1]),
                                          Shipped(kFiles[2])};
  const int chosen = data[0] % 3;
  std::filesystem::create_directories(fz::ScratchDir() + "/run");
  std::string path;
  for (int i = 0; i < 3; ++i) {
    const std::string text = i == chosen ? fz::Text(data + 1, size - 1) : kShipped[i];
    const std::string written = fz::WriteScratch(std::string("run/") + kFiles[i], text);
    if (i == chosen) path = written;
  }
  if (chosen == 0) (void)monofrontier::dataset::ReadCalibration(path);
  if (chosen == 1) (void)monofrontier::dataset::ReadTumTrajectory(path);
  monofrontier::dataset::ReaderOptions options;
  auto reader = monofrontier::dataset::DatasetReader::Open(fz::ScratchDir() + "/run", options);
  if (reader.ok() && reader->size() > 0) (void)reader->Odometry(reader->size() - 1);
  return 0;
}
