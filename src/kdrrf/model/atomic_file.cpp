#include "kdrrf/model/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace kdrrf {
namespace {

[[noreturn]] void failWrite(const std::string& path, const char* step, int error) {
  throw FileWriteError(path + ": cannot " + step + ": " + std::strerror(error));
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

}  // namespace

void writeFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) failWrite(tmp, "create", errno);
  try {
    writeAndSync(fd, content, tmp);
  } catch (...) {
    ::close(fd);
    std::remove(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    const int error = errno;
    std::remove(tmp.c_str());
    failWrite(tmp, "close", error);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(tmp.c_str());
    failWrite(path, "replace", error);
  }
}

}  // namespace kdrrf
