// The kdrrf version that benchmark results and OMPL logs carry. Keep it in step with
// project(kdrrf VERSION ...) in CMakeLists.txt: tests/bench_test.cpp checks that the two agree.
#pragma once

namespace kdrrf::bench {

inline constexpr const char* kVersion = "0.2.0";
// The git commit the build was configured from ("abc1234", "-dirty" when the tree had changes;
// "unknown" outside a git checkout). CMakeLists.txt defines it for the one file that uses it.
const char* gitCommit();

}  // namespace kdrrf::bench
