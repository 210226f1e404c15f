// The results file: JSON Lines, one finished trial per line, appended as trials finish so that a
// crash loses at most the trials in flight. A line is written with one write() under a mutex and
// fsync'ed, so a reader sees whole lines; only a crash mid-write can leave a torn last line, which
// reading ignores and resuming cuts off before appending.
#pragma once

#include <cstddef>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace kdrrf::bench {

class ResultsFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ResultsText {
  std::vector<nlohmann::json> lines;  // every whole line, in file order (blank lines skipped)
  std::size_t kept_bytes = 0;         // length of the text that holds them
  std::string torn;                   // the torn last line, if any
  bool missing_newline = false;       // the last line is whole but its newline is missing
};

// Splits `text` into JSON lines. The last line is torn when it is not a JSON object (cut short by
// a crash); any other line that is not a JSON object throws ResultsFileError naming `name` and
// the line number.
ResultsText parseResultsText(const std::string& text, const std::string& name);
// The file's lines; a file that does not exist has none.
ResultsText readResultsFile(const std::string& path);
// readResultsFile, and cuts a torn last line off the file (or adds a missing newline) so that
// lines appended next start on a line of their own.
ResultsText repairResultsFile(const std::string& path);

// Appends lines to a results file; thread-safe. It holds an exclusive lock (flock) on the file for
// its lifetime, so that a second process on the same file fails at once instead of clobbering it.
class ResultsAppender {
 public:
  // Creates the file if needed and locks it; throws ResultsFileError when another process holds it.
  explicit ResultsAppender(const std::string& path);
  ~ResultsAppender();
  ResultsAppender(const ResultsAppender&) = delete;
  ResultsAppender& operator=(const ResultsAppender&) = delete;

  // Writes line.dump() and a newline with one write() and fsyncs; throws ResultsFileError, after
  // cutting off whatever part of the line reached the file.
  void append(const nlohmann::json& line);

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mutex_;
};

}  // namespace kdrrf::bench
