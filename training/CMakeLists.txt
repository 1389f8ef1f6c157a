# Training the CRF model on dataset runs with ground truth (training.h):
# stages 1-4 over recorded runs, tracks matched to the oracle's edges, the
# fit and its training-set score. No OpenGL, renderer, scenarios or harness
# (tests/architecture_test.cc): it trains on any dataset folder.
file(GLOB TRAINING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(monofrontier_training ${TRAINING_SOURCES})
add_library(monofrontier::training ALIAS monofrontier_training)
target_link_libraries(monofrontier_training
  PUBLIC monofrontier::core monofrontier::detector
  PRIVATE monofrontier::dataset monofrontier::scoring)
