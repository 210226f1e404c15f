// Where and when a benchmark ran, for the results' provenance and the OMPL log's preamble.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace kdrrf::bench {

std::string hostName();
// The CPU's model name from /proc/cpuinfo ("unknown" when it cannot be read).
std::string cpuModel();
// MemAvailable of a /proc/meminfo text, in bytes; nothing when the line is missing or malformed.
std::optional<std::uint64_t> parseMemAvailable(const std::string& meminfo);
// The system's MemAvailable now (from /proc/meminfo).
std::optional<std::uint64_t> memAvailableBytes();

// What one benchmark trial holds at its peak, measured (bench/host_info.cpp says how).
inline constexpr std::uint64_t kTrialFootprintBytes = 512ull << 20;

// Trials that fit at once: the cores (each trial plans on `threads` threads), and no more than the
// available memory holds at kTrialFootprintBytes each; at least 1.
int defaultJobs(unsigned cores, std::optional<std::uint64_t> available_bytes, int threads);
// defaultJobs for this machine now.
int defaultJobs(int threads = 1);

// The current UTC time as ISO 8601, e.g. 2024-05-01T12:34:56Z.
std::string utcTimestamp();

}  // namespace kdrrf::bench
