#include "kdrrf/bench/results_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace kdrrf::bench {
namespace {

// The JSON object on a line, or a discarded value when the line is not one.
nlohmann::json parseObject(const std::string& line) {
  nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  return j.is_object() ? j : nlohmann::json(nlohmann::json::value_t::discarded);
}

bool blank(const std::string& s) { return s.find_first_not_of(" \t\r") == std::string::npos; }

std::string errnoText() { return std::strerror(errno); }

}  // namespace

ResultsText parseResultsText(const std::string& text, const std::string& name) {
  ResultsText out;
  size_t start = 0, number = 0;
  while (start < text.size()) {
    const size_t newline = text.find('\n', start);
    const bool last = newline == std::string::npos || text.find_first_not_of(" \t\r\n", newline) == std::string::npos;
    const size_t end = newline == std::string::npos ? text.size() : newline;
    const std::string line = text.substr(start, end - start);
    ++number;
    if (!blank(line)) {
      nlohmann::json j = parseObject(line);
      if (j.is_discarded()) {
        if (!last) throw ResultsFileError(fmt::format("{}:{}: not a JSON object", name, number));
        out.torn = line;
        return out;
      }
      out.lines.push_back(std::move(j));
      out.missing_newline = newline == std::string::npos;
    }
    start = newline == std::string::npos ? text.size() : newline + 1;
    out.kept_bytes = start;
  }
  return out;
}

ResultsText readResultsFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (access(path.c_str(), F_OK) != 0) return {};
    throw ResultsFileError(fmt::format("{}: cannot read", path));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parseResultsText(text.str(), path);
}

ResultsText repairResultsFile(const std::string& path) {
  ResultsText r = readResultsFile(path);
  if (!r.torn.empty() && truncate(path.c_str(), static_cast<off_t>(r.kept_bytes)) != 0)
    throw ResultsFileError(fmt::format("{}: cannot cut off the torn last line: {}", path, errnoText()));
  if (r.missing_newline) {
    const int fd = open(path.c_str(), O_WRONLY | O_APPEND);
    const bool ok = fd >= 0 && write(fd, "\n", 1) == 1 && fsync(fd) == 0;
    if (fd >= 0) close(fd);
    if (!ok) throw ResultsFileError(fmt::format("{}: cannot end the last line: {}", path, errnoText()));
  }
  return r;
}

ResultsAppender::ResultsAppender(const std::string& path) : path_(path) {
  fd_ = open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw ResultsFileError(fmt::format("{}: cannot open for appending: {}", path, errnoText()));
  // One writer per results file: a second `bench run` on it would interleave and repair (cut) the
  // first one's lines. flock is released by the kernel when the process dies, even by kill -9.
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK)
      throw ResultsFileError(fmt::format(
          "{}: another `kdrrf bench run` holds this results file (it is locked); wait for that run to end "
          "or give another -o",
          path));
    throw ResultsFileError(fmt::format("{}: cannot lock: {}", path, std::strerror(error)));
  }
}

ResultsAppender::~ResultsAppender() {
  if (fd_ >= 0) close(fd_);
}

void ResultsAppender::append(const nlohmann::json& line) {
  const std::string text = line.dump() + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  struct stat before {};
  if (fstat(fd_, &before) != 0) throw ResultsFileError(fmt::format("{}: cannot stat: {}", path_, errnoText()));
  // One write() for the whole line: with O_APPEND it lands at the end in one piece. A short write
  // is finished by further writes; one that fails (disk full, file size limit) is cut off again, so
  // the lines before it stay as they were. A crash in between leaves the torn line that
  // repairResultsFile() removes.
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string reason = n < 0 ? errnoText() : "nothing written";
      const bool restored = done == 0 || ftruncate(fd_, before.st_size) == 0;
      throw ResultsFileError(fmt::format("{}: cannot append a line: {}{}", path_, reason,
                                         restored ? "; the lines before it are intact" : ""));
    }
    done += static_cast<size_t>(n);
  }
  if (fsync(fd_) != 0) throw ResultsFileError(fmt::format("{}: fsync failed: {}", path_, errnoText()));
}

}  // namespace kdrrf::bench
