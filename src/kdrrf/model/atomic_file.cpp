#include "kdrrf/model/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include <fmt/format.h>

namespace kdrrf {
namespace {

[[noreturn]] void failWrite(const std::string& path, const char* step, int error) {
  throw FileWriteError(fmt::format("{}: cannot {}: {}", path, step, std::strerror(error)));
}

// Writes everything and fsyncs, so that the rename cannot outlive the data after a crash.
void writeAndSync(int fd, const std::string& content, const std::string& path) {
  const char* p = content.data();
  size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) failWrite(path, "write", errno);
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) failWrite(path, "flush", errno);
}

std::string folderOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

// The rename is durable only once the folder's entry is on disk too.
void syncFolder(const std::string& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) failWrite(folder, "open the folder to flush it", errno);
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0) failWrite(folder, "flush the folder", error);
}

}  // namespace

int createTempBeside(const std::string& path, std::string& tmp) {
  // A hidden, unique name in the same folder: rename() stays on one file system, and two writers
  // of the same path never share a temporary.
  const std::filesystem::path p(path);
  tmp = (std::filesystem::path(folderOf(path)) / fmt::format(".{}.tmp-XXXXXX", p.filename().string())).string();
  std::vector<char> name(tmp.begin(), tmp.end());
  name.push_back('\0');
  const int fd = ::mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) failWrite(path, "create a temporary file beside it", errno);
  tmp.assign(name.data());
  return fd;
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  std::string tmp;
  const int fd = createTempBeside(path, tmp);
  try {
    // mkstemp makes the file 0600; the result is a normal user file like the ones it replaces.
    if (::fchmod(fd, 0644) != 0) failWrite(tmp, "set the mode of", errno);
    writeAndSync(fd, content, path);
  } catch (...) {
    ::close(fd);
    std::remove(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const int error = errno;
    std::remove(tmp.c_str());
    failWrite(path, "close", error);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(tmp.c_str());
    failWrite(path, "replace", error);
  }
  syncFolder(folderOf(path));
}

}  // namespace kdrrf
