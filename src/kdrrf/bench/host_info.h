// Where and when a benchmark ran, for the results' provenance and the OMPL log's preamble.
#pragma once

#include <string>

namespace kdrrf::bench {

std::string hostName();
// The CPU's model name from /proc/cpuinfo ("unknown" when it cannot be read).
std::string cpuModel();
// The current UTC time as ISO 8601, e.g. 2024-05-01T12:34:56Z.
std::string utcTimestamp();

}  // namespace kdrrf::bench
