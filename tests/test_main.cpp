// Test entry point: MuJoCo's handlers throw instead of waiting for Enter, as in the CLI.
#include <gtest/gtest.h>

#include "kdrrf/model/mujoco_support.h"

int main(int argc, char** argv) {
  kdrrf::installMujocoHandlers();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
