// The kdrrf version that benchmark results and OMPL logs carry. Keep it in step with
// project(kdrrf VERSION ...) in CMakeLists.txt: tests/bench_test.cpp checks that the two agree.
#pragma once

namespace kdrrf::bench {

inline constexpr const char* kVersion = "0.2.0";
// The git commit that was built ("abc1234", "-dirty" when the tree had changes; "unknown" outside
// a git checkout). Defined in the generated git_commit.cpp, refreshed at every build
// (cmake/git_commit.cmake).
const char* gitCommit();

}  // namespace kdrrf::bench
