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

// Writes `content` to a unique temporary file beside `path` (mkstemp), fsyncs it, renames it over
// `path` (atomic on POSIX) and fsyncs the folder. On failure removes the temporary file and throws
// FileWriteError naming the path and the system's reason; `path` is then left as it was.
void writeFileAtomically(const std::string& path, const std::string& content);

// Creates `.<name>.tmp-XXXXXX` in the folder of `path` and returns its open descriptor, its name in
// `tmp`; throws FileWriteError naming `path` when the folder cannot take a file. Output checks use
// it as a probe, so that "writable" means what the write itself will find.
int createTempBeside(const std::string& path, std::string& tmp);

}  // namespace kdrrf
