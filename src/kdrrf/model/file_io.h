// Whole-file reads and writes with clear errors. Writes are atomic: the text goes to path.tmp and is
// renamed over path, so a reader (or a crash) never leaves a half-written file.
#pragma once

#include <string>

namespace kdrrf {

// Throws std::runtime_error naming the file and the reason.
void writeFileAtomically(const std::string& path, const std::string& text);
std::string readFile(const std::string& path);

}  // namespace kdrrf
