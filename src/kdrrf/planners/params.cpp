#include "kdrrf/planners/params.h"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

namespace kdrrf {
namespace {

bool parseDouble(const std::string& s, double& out) {
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

}  // namespace

void ParamSet::declare(const std::string& name, Param p) {
  if (params_.count(name)) throw std::logic_error("parameter declared twice: " + name);
  params_[name] = std::move(p);
}

void ParamSet::declareReal(const std::string& name, double value, double lo, double hi, const std::string& help,
                           const std::string& unit) {
  declare(name, {Kind::Real, value, lo, hi, "", {}, help, unit});
}

void ParamSet::declareInt(const std::string& name, long value, long lo, long hi, const std::string& help,
                          const std::string& unit) {
  declare(name,
          {Kind::Int, static_cast<double>(value), static_cast<double>(lo), static_cast<double>(hi), "", {}, help, unit});
}

void ParamSet::declareBool(const std::string& name, bool value, const std::string& help) {
  declare(name, {Kind::Bool, value ? 1.0 : 0.0, 0, 1, "", {}, help, ""});
}

void ParamSet::declareChoice(const std::string& name, const std::string& value, std::vector<std::string> choices,
                             const std::string& help) {
  declare(name, {Kind::Choice, 0, 0, 0, value, std::move(choices), help, ""});
}

void ParamSet::set(const std::string& name, const std::string& value) {
  auto it = params_.find(name);
  if (it == params_.end()) {
    std::string known;
    for (const auto& [n, p] : params_) known += (known.empty() ? "" : ", ") + n;
    throw ParamError(fmt::format("unknown parameter '{}' (known: {})", name, known));
  }
  Param& p = it->second;
  switch (p.kind) {
    case Kind::Real:
    case Kind::Int: {
      double v = 0;
      if (!parseDouble(value, v)) throw ParamError(fmt::format("parameter '{}': '{}' is not a number", name, value));
      if (p.kind == Kind::Int && v != std::floor(v))
        throw ParamError(fmt::format("parameter '{}': '{}' is not an integer", name, value));
      if (v < p.lo || v > p.hi)
        throw ParamError(fmt::format("parameter '{}': {} is outside [{}, {}]", name, value, p.lo, p.hi));
      p.value = v;
      break;
    }
    case Kind::Bool:
      if (value == "true" || value == "1") p.value = 1;
      else if (value == "false" || value == "0") p.value = 0;
      else throw ParamError(fmt::format("parameter '{}': '{}' is not true/false", name, value));
      break;
    case Kind::Choice: {
      bool ok = false;
      for (const auto& c : p.choices) ok = ok || c == value;
      if (!ok) throw ParamError(fmt::format("parameter '{}': '{}' is not one of {}", name, value, fmt::join(p.choices, "|")));
      p.word = value;
      break;
    }
  }
}

void ParamSet::setAssignment(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ParamError(fmt::format("'{}' is not of the form name=value", assignment));
  set(assignment.substr(0, eq), assignment.substr(eq + 1));
}

const ParamSet::Param& ParamSet::get(const std::string& name, Kind kind) const {
  auto it = params_.find(name);
  if (it == params_.end() || it->second.kind != kind) throw std::logic_error("no such parameter of that type: " + name);
  return it->second;
}

double ParamSet::real(const std::string& name) const { return get(name, Kind::Real).value; }
long ParamSet::integer(const std::string& name) const { return static_cast<long>(get(name, Kind::Int).value); }
bool ParamSet::boolean(const std::string& name) const { return get(name, Kind::Bool).value != 0; }
const std::string& ParamSet::choice(const std::string& name) const { return get(name, Kind::Choice).word; }

std::string ParamSet::text(const std::string& name) const {
  auto it = params_.find(name);
  if (it == params_.end()) throw std::logic_error("no such parameter: " + name);
  const Param& p = it->second;
  switch (p.kind) {
    case Kind::Real: return fmt::format("{}", p.value);
    case Kind::Int: return fmt::format("{}", static_cast<long>(p.value));
    case Kind::Bool: return p.value != 0 ? "true" : "false";
    case Kind::Choice: return p.word;
  }
  return "";
}

nlohmann::json ParamSet::toJson() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, p] : params_) {
    switch (p.kind) {
      case Kind::Real: j[name] = p.value; break;
      case Kind::Int: j[name] = static_cast<long>(p.value); break;
      case Kind::Bool: j[name] = p.value != 0; break;
      case Kind::Choice: j[name] = p.word; break;
    }
  }
  return j;
}

nlohmann::json ParamSet::declarations() const {
  const nlohmann::json values = toJson();
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, p] : params_) {
    nlohmann::json d = {{"value", values[name]}, {"help", p.help}};
    switch (p.kind) {
      case Kind::Real: d["type"] = "real", d["min"] = p.lo, d["max"] = p.hi, d["unit"] = p.unit; break;
      case Kind::Int:
        d["type"] = "int", d["min"] = static_cast<long>(p.lo), d["max"] = static_cast<long>(p.hi), d["unit"] = p.unit;
        break;
      case Kind::Bool: d["type"] = "bool"; break;
      case Kind::Choice: d["type"] = "choice", d["choices"] = p.choices; break;
    }
    j[name] = d;
  }
  return j;
}

std::string ParamSet::valueWithUnit(const std::string& name) const {
  const Param& p = params_.at(name);
  return p.unit.empty() ? text(name) : text(name) + " " + p.unit;
}

std::string ParamSet::range(const std::string& name) const {
  const Param& p = params_.at(name);
  switch (p.kind) {
    case Kind::Real:
    case Kind::Int: return fmt::format("in [{}, {}]", p.lo, p.hi);
    case Kind::Bool: return "true|false";
    case Kind::Choice: return fmt::format("{}", fmt::join(p.choices, "|"));
  }
  return "";
}

std::string ParamSet::describe() const {
  std::string out;
  for (const auto& [name, p] : params_)
    out += fmt::format("  {:<28} {:<14} {:<20} {}\n", name, valueWithUnit(name), range(name), p.help);
  return out;
}

}  // namespace kdrrf
