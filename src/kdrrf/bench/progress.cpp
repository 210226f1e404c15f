#include "kdrrf/bench/progress.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace kdrrf::bench {

std::string formatDuration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  if (s >= 3600) return fmt::format("{}h {:02}m", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{}m {:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

std::string eta(const Progress& p) {
  if (p.done <= 0) return "--";
  return formatDuration(p.elapsed_s / p.done * std::max(0, p.total - p.done));
}

std::string progressBar(const Progress& p, int width) {
  const int filled = p.total > 0 ? p.done * width / p.total : width;
  return fmt::format("[{}{}] {:>{}}/{}  ok {}  err {}  running {}  {}  ETA {}", std::string(filled, '#'),
                     std::string(width - filled, '-'), p.done, fmt::format("{}", p.total).size(), p.total, p.successes,
                     p.errors, p.running, formatDuration(p.elapsed_s), eta(p));
}

std::string progressLine(const nlohmann::json& line, const Progress& p) {
  const std::string outcome = line.value("outcome", "?");
  if (outcome == "error")
    return fmt::format("[{}/{}] {}: error: {}", p.done, p.total, line.value("key", "?"), line.value("message", ""));
  return fmt::format("[{}/{}] {}: {}, {:.1f} s planning, {} actions", p.done, p.total, line.value("key", "?"), outcome,
                     line.value("planning_time_s", 0.0), line.value("num_actions", 0));
}

}  // namespace kdrrf::bench
