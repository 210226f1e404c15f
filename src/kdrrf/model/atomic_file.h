// Writing a file so that readers see either the old content or the whole new content, never a
// partial file, even if the process dies mid-write: scenes, exported models and logs all use it.
#pragma once

#include <stdexcept>
#include <string>

namespace kdrrf {

class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes `content` to `path + ".tmp"`, flushes it to disk and renames it over `path` (rename is
// atomic on POSIX). On failure removes the temporary file and throws FileWriteError.
void writeFileAtomically(const std::string& path, const std::string& content);

}  // namespace kdrrf
