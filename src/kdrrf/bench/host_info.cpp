#include "kdrrf/bench/host_info.h"

#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <fstream>
#include <sstream>
#include <thread>

namespace kdrrf::bench {

std::string hostName() {
  char name[256] = {0};
  if (gethostname(name, sizeof(name) - 1) != 0 || name[0] == '\0') return "unknown";
  return name;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    const size_t start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? "unknown" : line.substr(start);
  }
  return "unknown";
}

std::optional<std::uint64_t> parseMemAvailable(const std::string& meminfo) {
  std::istringstream in(meminfo);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream fields(line.substr(13));
    std::uint64_t kib = 0;
    std::string unit;
    if (!(fields >> kib >> unit) || unit != "kB") return std::nullopt;
    return kib * 1024;
  }
  return std::nullopt;
}

std::optional<std::uint64_t> memAvailableBytes() {
  std::ifstream in("/proc/meminfo");
  std::ostringstream text;
  text << in.rdbuf();
  return parseMemAvailable(text.str());
}

// kTrialFootprintBytes: `kdrrf plan` on the suites' largest scene kind (grasping, 36 objects, seed 1,
// one thread) peaked at 202 MiB resident (GNU time's "Maximum resident set size"; its mjData copies
// allocate 136 MB each, docs/scene-format.md, of which only the touched pages count); 512 MiB
// leaves room for a larger forest, a longer budget and buffers that fill.
int defaultJobs(unsigned cores, std::optional<std::uint64_t> available_bytes, int threads) {
  const int by_cores = static_cast<int>(std::max(1u, cores)) / std::max(1, threads);
  int jobs = std::max(1, by_cores);
  if (available_bytes) jobs = std::min<int>(jobs, static_cast<int>(*available_bytes / kTrialFootprintBytes));
  return std::max(1, jobs);
}

int defaultJobs(int threads) { return defaultJobs(std::thread::hardware_concurrency(), memAvailableBytes(), threads); }

std::string utcTimestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace kdrrf::bench
