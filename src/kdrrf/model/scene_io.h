// Scene files: the YAML format of docs/scene-format.md, read into a kdrrf::Scene and written back.
// Reading checks everything (model/scene_validation.h) and reports the first problem with the file
// and line it sits on; writing prints every number exactly, so load -> save -> load is lossless.
#pragma once

#include <map>
#include <stdexcept>
#include <string>

#include "kdrrf/model/scene.h"

namespace kdrrf {

// A scene file that cannot be read or is not a valid scene. The message is
// "source:line: field: reason", e.g. "table.yaml:12: objects[3].mass: must be greater than 0, got -1";
// the line (1-based) is left out when there is none (a file that cannot be opened), the field for
// YAML syntax errors. A file that cannot be opened or read also carries the errno value of why.
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string source, int line, std::string field, std::string reason, int error_number = 0);

  const std::string& source() const { return source_; }
  int line() const { return line_; }  // 0: no line
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }
  int errorNumber() const { return error_number_; }  // 0: the content is wrong, not the file access

 private:
  std::string source_;
  int line_;
  std::string field_;
  std::string reason_;
  int error_number_;
};

// Where each field of a parsed file sits, so that checks made after parsing (the start
// configuration's IK, tasks/start_configuration.h) can report "file:line: field: reason" too.
class SceneLines {
 public:
  const std::string& source() const { return source_; }
  // The line of a field path ("robot.start_tool"), or of the nearest enclosing field the file
  // spells out; the document's first line when none is.
  int lineOf(std::string field) const;

 private:
  friend Scene parseScene(const std::string&, const std::string&, SceneLines*);
  std::string source_;
  std::map<std::string, int> lines_;
  int root_line_ = 1;
};

// Parses a scene from YAML text; `source_name` is the file name used in error messages. With
// `lines`, also records where each field sits.
Scene parseScene(const std::string& yaml_text, const std::string& source_name, SceneLines* lines = nullptr);
Scene loadScene(const std::string& path, SceneLines* lines = nullptr);
// A scene file's text; SceneError (no line, with its errorNumber) when it cannot be read.
std::string readSceneFile(const std::string& path);

// The scene as YAML in the documented format, every field written out (defaults included).
std::string sceneToYaml(const Scene& scene);
// Validates the scene (an invalid one is not written) and writes it atomically: `path.tmp`, then a
// rename, so `path` is never left half-written.
void saveScene(const Scene& scene, const std::string& path);

}  // namespace kdrrf
