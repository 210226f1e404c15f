// The results-file reader of `bench run` (resume), `merge` and `report`: JSON Lines -> records.
#include "fuzz_support.h"
#include "kdrrf/bench/result_line.h"
#include "kdrrf/bench/results_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = kdrrf::fuzz::text(data, size);
  kdrrf::bench::ResultsText text;
  try {
    text = kdrrf::bench::parseResultsText(input, "fuzz.jsonl");
  } catch (const kdrrf::bench::ResultsFileError&) {
    return 0;
  }
  // Repair keeps exactly the whole lines: the kept text reads back as the same lines, untorn.
  if (text.kept_bytes > input.size()) kdrrf::fuzz::broken("kept more bytes than the input has");
  const kdrrf::bench::ResultsText kept = kdrrf::bench::parseResultsText(input.substr(0, text.kept_bytes), "kept");
  if (kept.lines != text.lines || !kept.torn.empty()) kdrrf::fuzz::broken("the kept text is not the whole lines");
  for (const nlohmann::json& line : text.lines) {
    try {
      kdrrf::bench::parseRecord(line);
    } catch (const kdrrf::bench::RecordError&) {
    }
  }
  return 0;
}
