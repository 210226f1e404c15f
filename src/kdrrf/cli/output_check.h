// Outputs are checked before any work starts, so that an unwritable -o is reported at once and
// not after minutes of planning. A check creates (and removes) a probe file where the output will
// go: as root, permission bits say little, and only a real file tells a read-only or missing folder.
#pragma once

#include <string>

namespace kdrrf::cli {

// Throws std::runtime_error naming `option` and `path` unless a file can be written at `path`.
void requireWritableFile(const std::string& option, const std::string& path);
// Throws std::runtime_error naming `option` and `path` unless `path` is a folder that files can be
// written in, or one that can be created (its nearest existing ancestor is such a folder). Creates
// nothing.
void requireWritableFolder(const std::string& option, const std::string& path);

}  // namespace kdrrf::cli
