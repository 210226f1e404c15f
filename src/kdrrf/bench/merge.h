// Joining results files (the shards of one benchmark, or runs of different seed ranges): one line
// per trial key, in a stable order.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace kdrrf::bench {

class MergeConflict : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct NamedLines {
  std::string name;  // for messages: the file the lines come from
  std::vector<nlohmann::json> lines;
};

// Every key once: identical duplicates (the same file given twice) are kept once; two different
// lines under one key throw MergeConflict naming the key and both files. Sorted by suite, task
// (task registry order), planner (planner registry order), trial index and scene seed; lines that
// compare equal keep their input order. Throws RecordError (result_line.h) for a malformed line.
std::vector<nlohmann::json> mergeLines(const std::vector<NamedLines>& inputs);

// The order of mergeLines, on two results lines.
bool lineBefore(const nlohmann::json& a, const nlohmann::json& b);

}  // namespace kdrrf::bench
