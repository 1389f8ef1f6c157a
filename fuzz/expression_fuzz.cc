// libFuzzer target: the world expression parser on arbitrary text, over the
// variables a world typically declares.

#include <map>
#include <string>

#include "fuzz/fuzz_util.h"
#include "worlds/expression.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::map<std::string, double> kVariables = {
      {"corridor_width", 1.6}, {"door_angle_deg", 30.0}, {"zero", 0.0}, {"big", 1e300}};
  (void)monofrontier::worlds::EvaluateExpression(monofrontier::fuzz::Text(data, size),
                                                 kVariables);
  return 0;
}
