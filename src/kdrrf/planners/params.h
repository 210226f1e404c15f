// Declared, named planner parameters with ranges (as OMPL's ParamSet): every tunable of a planner
// is one of these, set from "name=value" text with a clear error, and logged with every result so
// that a run can be reproduced from its log alone.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace kdrrf {

class ParamError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class ParamSet {
 public:
  // A real number in [lo, hi], in `unit` ("" for none).
  void declareReal(const std::string& name, double value, double lo, double hi, const std::string& help,
                   const std::string& unit = "");
  // An integer in [lo, hi].
  void declareInt(const std::string& name, long value, long lo, long hi, const std::string& help,
                  const std::string& unit = "");
  void declareBool(const std::string& name, bool value, const std::string& help);
  // One of a fixed set of words.
  void declareChoice(const std::string& name, const std::string& value, std::vector<std::string> choices,
                     const std::string& help);

  // Parses and range-checks; throws ParamError naming the parameter and the reason.
  void set(const std::string& name, const std::string& value);
  // "name=value".
  void setAssignment(const std::string& assignment);

  double real(const std::string& name) const;
  long integer(const std::string& name) const;
  bool boolean(const std::string& name) const;
  const std::string& choice(const std::string& name) const;
  bool has(const std::string& name) const { return params_.count(name) > 0; }
  // The value as text that set() reads back to the same value.
  std::string text(const std::string& name) const;

  // All parameters with their current values (numbers as numbers, words as strings).
  nlohmann::json toJson() const;
  // Every parameter's declaration: {name: {type, value, min, max and unit (numbers) or choices, help}}.
  nlohmann::json declarations() const;
  // One line per parameter: name, value, range, help.
  std::string describe() const;
  // The value with its unit, and its range: "0.2 m/s", "in [0.001, 1]" (numbers); "" for the rest.
  std::string valueWithUnit(const std::string& name) const;
  std::string range(const std::string& name) const;

 private:
  enum class Kind { Real, Int, Bool, Choice };
  struct Param {
    Kind kind;
    double value = 0, lo = 0, hi = 0;
    std::string word;
    std::vector<std::string> choices;
    std::string help;
    std::string unit;
  };
  const Param& get(const std::string& name, Kind kind) const;
  void declare(const std::string& name, Param p);

  std::map<std::string, Param> params_;
};

}  // namespace kdrrf
