// libFuzzer target: the world loader (every field reader, expressions,
// geometry checks) on arbitrary YAML text. Relative files resolve against
// the shipped worlds/ folder, so seeds reach the mesh and image fields.

#include "fuzz/fuzz_util.h"
#include "worlds/world_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string yaml = monofrontier::fuzz::Text(data, size);
  (void)monofrontier::worlds::LoadWorldFromString(yaml, MF_SOURCE_DIR "/worlds/fuzz.yaml");
  return 0;
}
