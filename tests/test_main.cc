// Shared test main: every RNG that tests may touch is seeded identically so
// that a failure reproduces.
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  std::srand(20141214u);
  cv::theRNG().state = 20141214u;
  return RUN_ALL_TESTS();
}
