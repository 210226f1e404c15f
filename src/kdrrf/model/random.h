// The one random engine type of kdrrf. Every random choice flows from a seeded instance of it:
// mt19937_64's sequence is fixed by the C++ standard, so a seed means the same run everywhere.
#pragma once

#include <cstdint>
#include <random>

namespace kdrrf {

using Rng = std::mt19937_64;

// Uniform double in [lo, hi). Written out rather than std::uniform_real_distribution, whose output
// the standard leaves to the library: results stay identical across standard libraries.
inline double uniform(Rng& rng, double lo, double hi) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return lo + (hi - lo) * u;
}

// Uniform integer in [0, n).
inline int uniformIndex(Rng& rng, int n) { return static_cast<int>(uniform(rng, 0.0, static_cast<double>(n))); }

// A child seed for an independent stream (per trial, per thread), from a parent seed and an index.
inline std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (index + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace kdrrf
