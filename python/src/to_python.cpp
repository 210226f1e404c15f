#include "to_python.h"

#include <optional>
#include <vector>

#include <pybind11/numpy.h>

namespace kdrrf::python {
namespace py = pybind11;
namespace {

// The shape of a rectangular nested list of numbers (at least 2-D), or nullopt.
std::optional<std::vector<size_t>> numericShape(const nlohmann::json& j) {
  if (j.is_number()) return std::vector<size_t>{};
  if (!j.is_array() || j.empty()) return std::nullopt;
  const auto inner = numericShape(j.front());
  if (!inner) return std::nullopt;
  for (const auto& item : j) {
    const auto s = numericShape(item);
    if (!s || *s != *inner) return std::nullopt;
  }
  std::vector<size_t> shape{j.size()};
  shape.insert(shape.end(), inner->begin(), inner->end());
  return shape;
}

void flatten(const nlohmann::json& j, std::vector<double>& out) {
  if (j.is_number()) {
    out.push_back(j.get<double>());
    return;
  }
  for (const auto& item : j) flatten(item, out);
}

py::array_t<double> toArray(const nlohmann::json& j, const std::vector<size_t>& shape) {
  std::vector<double> values;
  flatten(j, values);
  py::array_t<double> a(std::vector<py::ssize_t>(shape.begin(), shape.end()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

}  // namespace

py::object toPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [key, value] : j.items()) d[py::str(key)] = toPython(value);
      return d;
    }
    case nlohmann::json::value_t::array: {
      if (const auto shape = numericShape(j); shape && shape->size() >= 2) return toArray(j, *shape);
      py::list l;
      for (const auto& item : j) l.append(toPython(item));
      return l;
    }
    default: return py::none();
  }
}

py::dict runToPython(const nlohmann::json& run) {
  nlohmann::json rest = run;
  const nlohmann::json frames = rest["trajectory"];
  rest.erase("trajectory");
  py::dict d = toPython(rest).cast<py::dict>();

  // Columns of the frames; each array keeps its shape when there are no frames.
  const size_t f = frames.size();
  const size_t n = f > 0 ? frames[0]["objects"].size() : 0;
  py::array_t<double> t(f), robot({f, size_t{7}}), tcp({f, size_t{4}}), objects({f, n, size_t{3}});
  py::array_t<long> cycle(f), action(f);
  py::list phase;
  for (size_t k = 0; k < f; ++k) {
    const auto& fr = frames[k];
    t.mutable_at(k) = fr["t"].get<double>();
    cycle.mutable_at(k) = fr["cycle"].get<long>();
    action.mutable_at(k) = fr["action"].get<long>();
    phase.append(fr["phase"].get<std::string>());
    for (size_t j = 0; j < 7; ++j) robot.mutable_at(k, j) = fr["robot"][j].get<double>();
    for (size_t j = 0; j < 4; ++j) tcp.mutable_at(k, j) = fr["tcp"][j].get<double>();
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < 3; ++j) objects.mutable_at(k, i, j) = fr["objects"][i][j].get<double>();
  }
  py::dict traj;
  traj["t"] = t, traj["phase"] = phase, traj["cycle"] = cycle, traj["action"] = action;
  traj["robot"] = robot, traj["tcp"] = tcp, traj["objects"] = objects;
  d["trajectory"] = traj;
  return d;
}

}  // namespace kdrrf::python
