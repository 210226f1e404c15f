// Running the kdrrf binary from a test, as a user would from a shell (tests that use it are built
// with KDRRF_BINARY, the binary's path).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace kdrrf::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs `kdrrf args` (a shell word list) in `dir`.
inline CommandResult kdrrf(const std::string& args, const std::string& dir) {
  const std::string cmd = "cd '" + dir + "' && '" KDRRF_BINARY "' " + args + " 2>&1";
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof(buf), pipe)) > 0;) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A whole file's bytes ("" when it cannot be read).
inline std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Starts `kdrrf args` in `dir` (stdout and stderr to dir/out.txt); returns its pid.
inline pid_t spawnKdrrf(const std::string& args, const std::string& dir) {
  const std::string cmd = "cd '" + dir + "' && exec '" KDRRF_BINARY "' " + args + " > out.txt 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Waits for the process for at most `seconds`; its wait status, or -1 when it is still running.
inline int waitFor(pid_t pid, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

}  // namespace kdrrf::testing
