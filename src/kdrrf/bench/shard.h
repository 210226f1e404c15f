// Splitting a benchmark's deterministic trial list into N disjoint slices, so that N machines (a
// Slurm job array) can run one each: the trial at position i of the list belongs to shard
// (i mod N) + 1. Interleaving spreads the long and the short tasks evenly over the shards.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace kdrrf::bench {

struct Shard {
  int index = 1;  // K, 1-based
  int count = 1;  // N
};

// "K/N" with 1 <= K <= N; throws std::invalid_argument saying what is wrong.
Shard parseShard(const std::string& text);
bool inShard(std::size_t position, const Shard& shard);
// The positions of a list of n trials that belong to the shard, in order.
std::vector<std::size_t> shardPositions(std::size_t n, const Shard& shard);

}  // namespace kdrrf::bench
