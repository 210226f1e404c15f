// The kdrrf version that benchmark results and OMPL logs carry. Keep it in step with
// project(kdrrf VERSION ...) in CMakeLists.txt: tests/bench_test.cpp checks that the two agree.
#pragma once

namespace kdrrf::bench {

inline constexpr const char* kVersion = "0.1.0";

}  // namespace kdrrf::bench
