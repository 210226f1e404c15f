// The planner parameter parser (planners/params.cpp): lines of name=value, as --param gives them,
// on a planner's full parameter set. A value it accepts must print as text that sets it again.
#include <sstream>

#include "fuzz_support.h"
#include "kdrrf/planners/planner_registry.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const kdrrf::ParamSet defaults = kdrrf::plannerParams("kdrrf", "relocating");
  kdrrf::ParamSet params = defaults;
  std::istringstream in(kdrrf::fuzz::text(data, size));
  for (std::string line; std::getline(in, line);) {
    try {
      params.setAssignment(line);
    } catch (const kdrrf::ParamError&) {
      continue;
    }
    const std::string name = line.substr(0, line.find('='));
    kdrrf::ParamSet again = defaults;
    again.set(name, params.text(name));  // ParamError here is a defect: text() wrote what set() refuses
    if (again.toJson()[name] != params.toJson()[name]) kdrrf::fuzz::broken("a value does not read back as itself");
  }
  return 0;
}
