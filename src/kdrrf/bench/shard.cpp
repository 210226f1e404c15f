#include "kdrrf/bench/shard.h"

#include <charconv>
#include <stdexcept>

#include <fmt/format.h>

namespace kdrrf::bench {
namespace {

bool parsePositive(const std::string& s, int& out) {
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && ptr == end && !s.empty() && out >= 1;
}

}  // namespace

Shard parseShard(const std::string& text) {
  const size_t slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !parsePositive(text.substr(0, slash), s.index) ||
      !parsePositive(text.substr(slash + 1), s.count))
    throw std::invalid_argument(fmt::format("--shard '{}': expected K/N with positive integers, e.g. 3/16", text));
  if (s.index > s.count)
    throw std::invalid_argument(fmt::format("--shard '{}': K must be between 1 and N = {}", text, s.count));
  return s;
}

bool inShard(std::size_t position, const Shard& shard) {
  return position % static_cast<std::size_t>(shard.count) == static_cast<std::size_t>(shard.index - 1);
}

std::vector<std::size_t> shardPositions(std::size_t n, const Shard& shard) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i)
    if (inShard(i, shard)) out.push_back(i);
  return out;
}

}  // namespace kdrrf::bench
