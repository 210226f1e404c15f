// Files under faults: atomic writes (unique temporaries, nothing torn), the results file's lock,
// outputs checked before any planning, a full disk (RLIMIT_FSIZE) and kill -9 during `plan`.
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "command_line.h"
#include "scratch_dir.h"

#include "kdrrf/bench/results_file.h"
#include "kdrrf/model/atomic_file.h"

namespace kdrrf {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::readText;

class Files : public testing::ScratchDirTest {
 protected:
  // The names in the scratch folder other than the test runner's own output files.
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      if (name != "stdout.txt" && name != "stderr.txt" && name != "out.txt") out.push_back(name);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  // Runs the kdrrf binary in the scratch folder, after the bash commands `before` (if any).
  Run inDir(const std::string& args, const std::string& before = "") const {
    const std::string out = path("stdout.txt"), err = path("stderr.txt");
    const std::string command =
        fmt::format("cd '{}' && {} exec '{}' {} >'{}' 2>'{}'", dir_.string(), before, KDRRF_BINARY, args, out, err);
    const int status = std::system(("bash -c \"" + command + "\"").c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read(out), read(err)};
  }
  // With the file size limit at `kib` KiB and SIGXFSZ ignored: a write past it fails with EFBIG, as
  // on a full disk.
  Run inDirWithFileLimit(int kib, const std::string& args) const {
    return inDir(args, fmt::format("trap '' XFSZ && ulimit -f {} &&", kib));
  }
};

// What a forked child did: its exit code and what it wrote to the pipe.
struct ChildResult {
  int exit_code = -1;
  std::string message;
};

// Runs `body` in a forked child; its return value is the exit code, `message` its report.
ChildResult inChild(const std::function<int(std::string& message)>& body) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    std::string message;
    const int code = body(message);
    if (!message.empty() && write(fds[1], message.data(), message.size()) < 0) _exit(99);
    _exit(code);
  }
  close(fds[1]);
  ChildResult r;
  char buf[4096];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) r.message.append(buf, static_cast<size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// ---------------------------------------------------------------------------------------------
// Atomic writes

TEST_F(Files, AtomicWriteReplacesWholeAndLeavesNoTemporary) {
  const std::string file = path("out.txt.json");
  writeFileAtomically(file, "first\n");
  writeFileAtomically(file, "second, longer\n");
  EXPECT_EQ(readText(file), "second, longer\n");
  EXPECT_EQ(entries(), std::vector<std::string>{"out.txt.json"});
  struct stat st {};
  ASSERT_EQ(stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);  // not mkstemp's 0600
}

// Two writers of one path: with a shared temporary name one could rename the other's half-written
// file; with unique names every result is one writer's whole text.
TEST_F(Files, ConcurrentAtomicWritersNeverMixTheirTexts) {
  const std::string file = path("shared.txt");
  const std::string a(200000, 'a'), b(100000, 'b');
  std::atomic<int> errors{0};
  const auto writer = [&](const std::string& text) {
    for (int k = 0; k < 30; ++k) {
      try {
        writeFileAtomically(file, text);
      } catch (const FileWriteError&) {
        ++errors;
      }
    }
  };
  std::thread t1(writer, a), t2(writer, b);
  for (int k = 0; k < 200; ++k) {
    const std::string now = readText(file);
    if (!now.empty()) {
      ASSERT_TRUE(now == a || now == b) << "a torn or mixed file of " << now.size() << " bytes";
    }
  }
  t1.join();
  t2.join();
  EXPECT_EQ(errors.load(), 0);
  const std::string last = readText(file);
  EXPECT_TRUE(last == a || last == b);
  EXPECT_EQ(entries(), std::vector<std::string>{"shared.txt"});
}

TEST_F(Files, AtomicWriteFailureNamesThePathAndTheReasonAndKeepsTheOldFile) {
  try {
    writeFileAtomically(path("missing/run.json"), "x");
    FAIL() << "wrote into a missing folder";
  } catch (const FileWriteError& e) {
    EXPECT_NE(std::string(e.what()).find(path("missing/run.json")), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
  }
  // A folder where the file should go: the rename fails, the temporary is removed.
  fs::create_directories(path("taken"));
  EXPECT_THROW(writeFileAtomically(path("taken"), "x"), FileWriteError);
  EXPECT_EQ(entries(), std::vector<std::string>{"taken"});
}

// ---------------------------------------------------------------------------------------------
// The results file's lock

TEST_F(Files, SecondResultsWriterInAnotherProcessFailsAtOnce) {
  const std::string file = path("results.jsonl");
  int ready[2], release[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(release), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    bench::ResultsAppender holder(file);
    holder.append(json{{"key", "held"}});
    char c = 1;
    if (write(ready[1], &c, 1) != 1) _exit(2);
    if (::read(release[0], &c, 1) != 1) _exit(3);
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  const auto start = std::chrono::steady_clock::now();
  try {
    bench::ResultsAppender second(file);
    ADD_FAILURE() << "a second process opened a locked results file";
  } catch (const bench::ResultsFileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find("another `kdrrf bench run` holds this results file"), std::string::npos) << what;
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));  // at once, no waiting
  ASSERT_EQ(write(release[1], &c, 1), 1);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  // Released with the process: the next writer gets it, and the held line is intact.
  bench::ResultsAppender next(file);
  EXPECT_EQ(bench::readResultsFile(file).lines.size(), 1u);
}

// The CLI: a `bench run` on a results file another process holds stops before running anything.
TEST_F(Files, BenchRunOnAHeldResultsFileFailsAtOnceAndTouchesNothing) {
  const std::string file = path("results.jsonl");
  std::ofstream(file) << "{\"key\":\"someone else's\"}\n";
  const int fd = open(file.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);  // as another bench run's ResultsAppender does
  const auto start = std::chrono::steady_clock::now();
  const Run r = inDir("bench run --suite quick --tasks grasping --trials 1 --jobs 1 -o " + file);
  close(fd);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find(file + ": another `kdrrf bench run` holds this results file"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("to run"), std::string::npos) << "it planned the trials: " << r.out;
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_EQ(readText(file), "{\"key\":\"someone else's\"}\n");
}

// ---------------------------------------------------------------------------------------------
// Outputs checked before any work

TEST_F(Files, EveryOutputIsCheckedBeforePlanning) {
  ASSERT_EQ(inDir("scene generate --task grasping --objects 4 --obstacles 0 -o scene.yaml").exit_code, 0);
  std::ofstream(path("a-file")) << "x";
  fs::create_directories(path("a-folder"));
  ASSERT_EQ(inDir("plan scene.yaml --budget 30 --no-pictures -o run.json").exit_code, 0);
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"plan scene.yaml --budget 300 -o missing/run.json",
       "-o missing/run.json: cannot be written: the folder missing does not exist"},
      {"plan scene.yaml --budget 300 -o a-folder", "-o a-folder: is a folder; give a file name"},
      {"plan scene.yaml --budget 300 -o run2.json --pictures a-file", "--pictures a-file: exists and is not a folder"},
      {"demo --budget 300 -o a-file", "-o a-file: exists and is not a folder"},
      {"render run.json -o a-file", "-o a-file: exists and is not a folder"},
      {"view run.json -o a-folder", "-o a-folder: is a folder; give a file name"},
      {"scene generate --task grasping -o missing/s.yaml", "-o missing/s.yaml: cannot be written: the folder missing"},
      {"render run.json -o a-file/pictures", "-o a-file/pictures: cannot be created: "},
      {"scene export scene.yaml -o a-folder", "-o a-folder: is a folder; give a file name"},
      {"bench run --suite quick --trials 1 -o missing/r.jsonl", "-o missing/r.jsonl: cannot be written"},
      {"bench run --suite quick --trials 1 -o r.jsonl --runs-dir a-file", "--runs-dir a-file: exists and is not a folder"},
  };
  for (const Case& c : cases) {
    const auto start = std::chrono::steady_clock::now();
    const Run r = inDir(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find("kdrrf: error: " + c.expected), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.out, "") << c.args << ": printed before failing";
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10)) << c.args << " planned first";
  }
  // Nothing was created on the way.
  EXPECT_EQ(entries(), (std::vector<std::string>{"a-file", "a-folder", "run.json", "scene.yaml"}));
}

// ---------------------------------------------------------------------------------------------
// A full disk

// The lines already in a results file stay exactly as they were when an append hits the limit.
TEST_F(Files, FullDiskWhileAppendingResultsKeepsTheLinesBefore) {
  const std::string file = path("results.jsonl");
  {
    bench::ResultsAppender results(file);
    results.append(json{{"key", "a"}, {"n", 1}});
    results.append(json{{"key", "b"}, {"n", 2}});
  }
  const std::string before = readText(file);
  const ChildResult child = inChild([&](std::string& message) {
    signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{before.size() + 10, before.size() + 10};
    if (setrlimit(RLIMIT_FSIZE, &limit) != 0) return 2;
    try {
      bench::ResultsAppender results(file);
      results.append(json{{"key", "c"}, {"text", std::string(1000, 'x')}});
    } catch (const bench::ResultsFileError& e) {
      message = e.what();
      return 1;
    }
    return 0;
  });
  EXPECT_EQ(child.exit_code, 1) << child.message;
  EXPECT_NE(child.message.find(file + ": cannot append a line: File too large"), std::string::npos) << child.message;
  EXPECT_NE(child.message.find("the lines before it are intact"), std::string::npos) << child.message;
  EXPECT_EQ(readText(file), before);
}

// A run file and pictures under a file size limit: a clear error, the old files untouched and no
// temporary left behind.
TEST_F(Files, FullDiskWhileWritingRunFilesAndPicturesKeepsTheOldOnes) {
  ASSERT_EQ(inDir("scene generate --task grasping --objects 4 --obstacles 0 -o scene.yaml").exit_code, 0);
  Run r = inDir("plan scene.yaml --budget 30 --no-pictures -o run.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string old_run = readText(path("run.json"));
  ASSERT_GT(old_run.size(), 8u * 1024);

  r = inDirWithFileLimit(8, "plan scene.yaml --budget 30 --no-pictures -o run.json");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("kdrrf: error: run.json: cannot write: File too large"), std::string::npos) << r.err;
  EXPECT_EQ(readText(path("run.json")), old_run);

  fs::create_directories(path("pictures"));
  std::ofstream(path("pictures/start.png")) << "old picture";
  r = inDirWithFileLimit(8, "render run.json -o pictures");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot write: File too large"), std::string::npos) << r.err;
  EXPECT_EQ(readText(path("pictures/start.png")), "old picture");
  for (const auto& e : fs::directory_iterator(path("pictures")))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  EXPECT_EQ(entries(), (std::vector<std::string>{"pictures", "run.json", "scene.yaml"}));
}

// ---------------------------------------------------------------------------------------------
// kill -9 during plan

// Killed at any moment, `plan` leaves the old run file or a whole new one, never a torn one. The
// old file carries a marker, so that a new one (the same run, written again) is told from it; the
// first kill comes before the run can have written anything and the last run is left to finish, so
// both outcomes are seen.
TEST_F(Files, KillNineDuringPlanLeavesTheOldOrTheNewRunFile) {
  ASSERT_EQ(inDir("scene generate --task grasping --objects 4 --obstacles 0 -o scene.yaml").exit_code, 0);
  const std::string plan = "plan scene.yaml --budget 30 --no-pictures -o run.json";
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(inDir(plan).exit_code, 0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  json marked = json::parse(readText(path("run.json")));
  marked["old_file"] = true;
  const std::string old_run = marked.dump();

  int old_kept = 0, new_written = 0;
  constexpr int kKills = 12;
  for (int k = 0; k <= kKills; ++k) {
    writeFileAtomically(path("run.json"), old_run);
    const pid_t pid = testing::spawnKdrrf(plan, dir_.string());
    int status = 0;
    if (k < kKills) {
      // Spread over the whole run, the last ones past its end (the write itself).
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds * 1.3 * k / kKills));
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
    } else {
      waitpid(pid, &status, 0);
      ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the run left to finish failed";
    }
    const std::string now = readText(path("run.json"));
    if (now == old_run) {
      ++old_kept;
      continue;
    }
    json run;
    ASSERT_NO_THROW(run = json::parse(now)) << "kill after " << seconds * 1.3 * k / kKills << " s left a torn file";
    EXPECT_EQ(run.at("format"), "kdrrf-run/1");
    EXPECT_FALSE(run.contains("old_file")) << "a file that is neither the old one nor the run's";
    ++new_written;
  }
  EXPECT_GT(old_kept, 0) << "no kill came before the write";
  EXPECT_GT(new_written, 0) << "no run wrote its file";
  RecordProperty("old_kept", old_kept);
  RecordProperty("new_written", new_written);
}

}  // namespace
}  // namespace kdrrf
