// Everything kdrrf needs from MuJoCo 2.2.2 beyond the plain C API, in one place: RAII owners, error
// handlers that throw instead of waiting for Enter, loading a model from an in-memory MJCF string,
// and a full save/restore of the simulation state (mj_getState arrives only in 2.3.6).
// Every call whose API changed in later MuJoCo versions is kept behind this header.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

namespace kdrrf {

// Raised for anything MuJoCo reports as an error (through mju_user_error) and for simulation
// conditions we treat as errors: a full contact or constraint buffer, a diverged state.
class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

// Installs mju_user_error (throws MujocoError) and mju_user_warning (logs to stderr). Idempotent and
// thread-safe; every entry point (CLI main, test main, World constructor) calls it.
void installMujocoHandlers();

// Compiles an MJCF document held in memory. `name` is used in error messages.
MjModelPtr loadModelFromXml(const std::string& xml, const std::string& name);

// Throws MujocoError if a step filled the contact or constraint buffer or found a bad number.
// MuJoCo 2.2.2 only warns (once) and drops contacts; a dropped contact is a wrong prediction.
void checkSimulationWarnings(const mjData* d);

// The whole simulation state of an mjData, saved and restored by hand (no mj_getState in 2.2.2).
// qacc_warmstart is part of it: without it a replay after contact is not bit-identical.
struct SimSnapshot {
  double time = 0;
  std::vector<mjtNum> qpos, qvel, act, ctrl, qacc_warmstart, qfrc_applied, xfrc_applied;
  std::vector<mjtNum> mocap_pos, mocap_quat;

  static SimSnapshot capture(const mjModel* m, const mjData* d);
  void restore(const mjModel* m, mjData* d) const;
};

}  // namespace kdrrf
