// libFuzzer target: the scenario loader and, for scenarios that load, the
// resolver (world with set/jitter, trajectory, collision check) with a small
// frame limit so one input stays fast. Worlds resolve against scenarios/.

#include "fuzz/fuzz_util.h"
#include "scenarios/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace sc = monofrontier::scenarios;
  auto scenario = sc::LoadScenarioFromString(monofrontier::fuzz::Text(data, size),
                                             MF_SOURCE_DIR "/scenarios/fuzz.yaml");
  if (scenario.ok()) (void)sc::ResolveScenario(*scenario, /*max_frames=*/2000);
  return 0;
}
