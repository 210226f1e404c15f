// Ctrl-C and SIGTERM (Slurm's time limit, `kill`) for the long commands: the first one asks the
// run to stop where it is (the planner's budget polls the flag; finished lines and files are kept
// whole), the second ends the process at once (the default action, re-armed by the first). The
// command then exits with the shell's code for the signal: 130 for SIGINT, 143 for SIGTERM.
#pragma once

#include <atomic>

namespace kdrrf::cli {

class StopSignals {
 public:
  StopSignals();   // installs the handlers for SIGINT and SIGTERM
  ~StopSignals();  // restores the default actions
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  const std::atomic<bool>& flag() const;
  bool stopped() const { return flag().load(); }
  // 128 + the first signal's number.
  int exitCode() const;
};

}  // namespace kdrrf::cli
