// libFuzzer target: the suite loader (matrix expansion over the shipped
// base scenarios in scenarios/).

#include "fuzz/fuzz_util.h"
#include "scenarios/suite.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)monofrontier::scenarios::LoadSuiteFromString(monofrontier::fuzz::Text(data, size),
                                                     MF_SOURCE_DIR "/scenarios/fuzz.yaml");
  return 0;
}
