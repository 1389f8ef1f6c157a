// libFuzzer target: the CRF model loader on arbitrary YAML text.

#include "detector/crf_model.h"
#include "fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)monofrontier::detector::LoadCrfModelFromString(monofrontier::fuzz::Text(data, size),
                                                       "fuzz_model.yaml");
  return 0;
}
