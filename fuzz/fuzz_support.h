// What the libFuzzer harnesses share: the input as a string, and the rule that a reader may fail
// only with its own documented error type. Any other exception escapes the harness, and libFuzzer
// reports it as a crash ("deadly signal" after std::terminate), so it becomes a defect to fix.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace kdrrf::fuzz {

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A property the reader promises was broken: stop with a message libFuzzer keeps.
[[noreturn]] inline void broken(const char* what) {
  __builtin_printf("fuzz property broken: %s\n", what);
  __builtin_trap();
}

}  // namespace kdrrf::fuzz
