// What benchmark results and OMPL logs say about the code that produced them: the version
// (kdrrf/version.h, from CMakeLists.txt) and the git commit.
#pragma once

#include "kdrrf/version.h"

namespace kdrrf::bench {

// The git commit that was built ("abc1234", "-dirty" when the tree had changes; "unknown" outside
// a git checkout). Defined in the generated git_commit.cpp, refreshed at every build
// (cmake/git_commit.cmake).
const char* gitCommit();

}  // namespace kdrrf::bench
