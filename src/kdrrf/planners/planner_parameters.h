// Every parameter of the forest engine, declared once: name, type, range, unit, one line of help,
// the ForestSettings member it sets (whose initialiser is its default) and the source of that
// default. `kdrrf params`, the run file, Python and docs/parameters.md all read this table.
#pragma once

#include <string>
#include <vector>

#include "kdrrf/planners/forest_settings.h"
#include "kdrrf/planners/params.h"

namespace kdrrf {

// Where a preset's value of a parameter comes from.
struct ParamSource {
  enum class Kind {
    Paper,       // the kdRRF paper (ICRA 2023) prescribes it
    DhrrtPaper,  // the dhRRT paper (IROS 2022) prescribes it
    Ours,        // ours: a value the papers leave open, or an addition (docs/planners.md measures it)
    Engine,      // what executing on a robot needs and the papers do not speak of; not the algorithm
  };
  Kind kind = Kind::Ours;
  std::string where;  // the place quoted, or the reason

  // "paper", "dhRRT paper", "ours", "engine".
  static const char* kindName(Kind kind);
  // "<kind>: <where>".
  std::string text() const { return std::string(kindName(kind)) + ": " + where; }
};

inline ParamSource fromPaper(std::string where) { return {ParamSource::Kind::Paper, std::move(where)}; }
inline ParamSource fromDhrrtPaper(std::string where) { return {ParamSource::Kind::DhrrtPaper, std::move(where)}; }
inline ParamSource ours(std::string where) { return {ParamSource::Kind::Ours, std::move(where)}; }
inline ParamSource fromEngine(std::string where) { return {ParamSource::Kind::Engine, std::move(where)}; }

// A parameter as `kdrrf params` and the docs show it.
struct PlannerParameter {
  std::string name;
  std::string unit;  // "" for none
  std::string help;  // one line: what it does
  // The source of the default: every preset that does not choose this parameter keeps it.
  ParamSource source;
};

// Every parameter, in declaration order (grouped as ForestSettings is).
const std::vector<PlannerParameter>& plannerParameters();

// Every parameter at its default, with its range, unit and help.
ParamSet forestPlannerParams();
// forestPlannerParams() with every parameter at its value in `settings`.
ParamSet paramsOf(const ForestSettings& settings);

}  // namespace kdrrf
