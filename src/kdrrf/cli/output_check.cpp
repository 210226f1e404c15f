#include "kdrrf/cli/output_check.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "kdrrf/model/atomic_file.h"

namespace kdrrf::cli {
namespace {

namespace fs = std::filesystem;

// A probe beside `path`, removed again; the FileWriteError it may throw already names its reason.
void probe(const std::string& option, const std::string& path, const std::string& shown) {
  try {
    std::string tmp;
    const int fd = createTempBeside(path, tmp);
    ::close(fd);
    std::remove(tmp.c_str());
  } catch (const FileWriteError& e) {
    const std::string what = e.what();
    const size_t reason = what.rfind(": ");
    throw std::runtime_error(fmt::format("{} {}: cannot be written: {}", option, shown,
                                         reason == std::string::npos ? what : what.substr(reason + 2)));
  }
}

}  // namespace

void requireWritableFile(const std::string& option, const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw std::runtime_error(fmt::format("{} {}: is a folder; give a file name", option, path));
  const fs::path folder = fs::path(path).parent_path();
  if (!folder.empty() && !fs::is_directory(folder, ec))
    throw std::runtime_error(fmt::format("{} {}: cannot be written: the folder {} does not exist", option, path,
                                         folder.string()));
  probe(option, path, path);
}

void requireWritableFolder(const std::string& option, const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec))
    throw std::runtime_error(fmt::format("{} {}: exists and is not a folder", option, path));
  // Nothing is created here: the nearest folder that exists must take the new ones.
  fs::path existing = fs::absolute(path, ec);
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  if (!fs::is_directory(existing, ec))
    throw std::runtime_error(
        fmt::format("{} {}: cannot be created: {} is not a folder", option, path, existing.string()));
  probe(option, (existing / "probe").string(), path);
}

}  // namespace kdrrf::cli
