// Everything kdrrf needs from MuJoCo 2.2.2 beyond the plain C API, in one place: RAII owners, error
// handling without undefined behaviour, loading a model from an in-memory MJCF string, and a full
// save/restore of the simulation state (mj_getState arrives only in 2.3.6).
// Every call whose API changed in later MuJoCo versions is kept behind this header.
//
// How MuJoCo's errors are handled (docs/planners.md, "MuJoCo errors"). MuJoCo 2.2.2 reports an
// error by calling mju_user_error and, if that returns, carries on (measured: mj_stackAlloc then
// hands out memory past the stack's end), so the handler must not return; and a C++ exception
// thrown through MuJoCo's C frames is undefined behaviour. So:
//  1. Errors do not happen in normal use. Scene validation bounds what reaches the model, the
//     builder sizes nconmax/njmax for the objects, and MuJoCo sizes the stack for njmax. A buffer
//     that fills anyway only sets d->warning: simulationProblem() turns that, and a diverged step
//     (mj_checkAcc resets the data and warns), into a failed rollout (world/transition.cpp).
//  2. Pipeline calls run inside mujocoCall(). It sets a jump point; the handler copies the message
//     into a thread_local buffer and longjmps back to it, skipping only MuJoCo's C frames and
//     lambdas that own nothing. mujocoCall then releases d's stack and throws MujocoError from
//     our own frame.
//  3. An error outside mujocoCall is a bug in kdrrf: the handler prints it and aborts, never
//     returning into MuJoCo.
// mj_loadXML needs no guard: MuJoCo's compiler installs its own handlers while it compiles and
// returns its errors in the error buffer (measured: "engine error: Stack overflow").
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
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

// Installs mju_user_error (back to the enclosing mujocoCall, or abort) and mju_user_warning (logs
// to stderr). Idempotent and thread-safe; every entry point (CLI main, test main, World) calls it.
void installMujocoHandlers();

namespace detail {
// The frame mujocoCall's jump returns to; throws MujocoError "<what>: MuJoCo error: <message>".
void runGuarded(mjData* d, const char* what, void (*call)(void*), void* context);
}  // namespace detail

// Runs `calls` (MuJoCo C calls only: nothing in it may own an object with a destructor) so that
// an mju_error inside them throws MujocoError naming `what` instead of unwinding through C frames.
// `d` (may be null) is the mjData the calls use: its stack is released after an error.
template <typename F>
void mujocoCall(mjData* d, const char* what, F&& calls) {
  detail::runGuarded(d, what, [](void* f) { (*static_cast<std::remove_reference_t<F>*>(f))(); }, &calls);
}

// Compiles an MJCF document held in memory. `name` is used in error messages.
MjModelPtr loadModelFromXml(const std::string& xml, const std::string& name);
// A fresh mjData of m; throws MujocoError when MuJoCo cannot make one.
MjDataPtr makeDataFor(const mjModel* m);
// The id of the named element; throws MujocoError when the model has none.
int requireId(const mjModel* m, mjtObj type, const std::string& name);
// The same with more in-memory files the MJCF refers to by name (a texture's PNG, say): name -> bytes.
MjModelPtr loadModelFromXml(const std::string& xml, const std::string& name,
                            const std::vector<std::pair<std::string, std::string>>& files);

// What went wrong in the steps since d's warnings were last cleared, "" when nothing: a full contact
// or constraint buffer (MuJoCo 2.2.2 only warns and drops contacts; a dropped contact is a wrong
// prediction) or a bad number in qpos, qvel or qacc (MuJoCo has reset d to qpos0 then).
std::string simulationProblem(const mjData* d);
// Throws MujocoError with simulationProblem(d) unless it is "".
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
