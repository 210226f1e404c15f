#include "kdrrf/model/mujoco_support.h"

#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <fmt/format.h>

#include "kdrrf/model/box_contact_guard.h"
#include "kdrrf/model/box_face_prefilter.h"

namespace kdrrf {
namespace {

// The innermost mujocoCall's jump point on this thread, and the last error's message. Both are
// thread_local: MuJoCo's handler is process-wide, but it runs on the thread that erred.
thread_local std::jmp_buf* t_jump = nullptr;
thread_local char t_message[1024];

// Never returns into MuJoCo (see the header): back to mujocoCall, or abort.
[[noreturn]] void leaveOnMujocoError(const char* msg) {
  std::snprintf(t_message, sizeof t_message, "%s", msg);
  if (!t_jump) {
    std::fprintf(stderr, "kdrrf: MuJoCo error outside mujocoCall (a bug in kdrrf): %s\n", msg);
    std::abort();
  }
  std::longjmp(*t_jump, 1);
}

void logMujocoWarning(const char* msg) { std::fprintf(stderr, "kdrrf: MuJoCo warning: %s\n", msg); }

template <typename T>
void copyOut(std::vector<mjtNum>& dst, const T* src, int n) {
  dst.assign(src, src + n);
}

void copyIn(mjtNum* dst, const std::vector<mjtNum>& src, int n, const char* what) {
  if (static_cast<int>(src.size()) != n)
    throw std::invalid_argument(std::string("SimSnapshot: size of ") + what + " does not match the model");
  if (n > 0) std::memcpy(dst, src.data(), sizeof(mjtNum) * n);
}

}  // namespace

void installMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = leaveOnMujocoError;
    mju_user_warning = logMujocoWarning;
  });
}

namespace detail {

void runGuarded(mjData* d, const char* what, void (*call)(void*), void* context) {
  std::jmp_buf jump;
  std::jmp_buf* const outer = t_jump;  // not changed after setjmp, so still valid after the jump
  if (setjmp(jump) == 0) {
    t_jump = &jump;
    call(context);
    t_jump = outer;
    return;
  }
  t_jump = outer;
  // The calls left their stack marks behind; no MuJoCo frame is active now.
  if (d) d->pstack = 0;
  throw MujocoError(fmt::format("{}: MuJoCo error: {}", what, t_message));
}

}  // namespace detail

MjModelPtr loadModelFromXml(const std::string& xml, const std::string& name) { return loadModelFromXml(xml, name, {}); }

MjModelPtr loadModelFromXml(const std::string& xml, const std::string& name,
                            const std::vector<std::pair<std::string, std::string>>& files) {
  installMujocoHandlers();
  installBoxContactGuard();
  installBoxFacePrefilter();
  // mjVFS holds 2000 file names of 1000 bytes: far too big for the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const auto add = [&](const std::string& file, const std::string& bytes) {
    if (mj_makeEmptyFileVFS(vfs.get(), file.c_str(), static_cast<int>(bytes.size())) != 0) {
      mj_deleteVFS(vfs.get());
      throw MujocoError("cannot create the in-memory file " + file + " for " + name);
    }
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), file.c_str())], bytes.data(), bytes.size());
  };
  const char* file = "kdrrf_model.xml";
  add(file, xml);
  for (const auto& [extra, bytes] : files) add(extra, bytes);

  char error[1024] = {0};
  mjModel* m = mj_loadXML(file, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!m) throw MujocoError(name + ": MJCF does not compile: " + error);
  return MjModelPtr(m);
}

std::string simulationProblem(const mjData* d) {
  if (d->warning[mjWARN_CONTACTFULL].number > 0)
    return "contact buffer full (nconmax): contacts would be dropped";
  if (d->warning[mjWARN_CNSTRFULL].number > 0)
    return "constraint buffer full (njmax): constraints would be dropped";
  for (const auto& [warning, what] : {std::pair{mjWARN_BADQPOS, "qpos"}, std::pair{mjWARN_BADQVEL, "qvel"},
                                      std::pair{mjWARN_BADQACC, "qacc"}})
    if (d->warning[warning].number > 0)
      return fmt::format("simulation diverged: bad number in {} (at degree of freedom {})", what,
                         d->warning[warning].lastinfo);
  return "";
}

void checkSimulationWarnings(const mjData* d) {
  if (std::string problem = simulationProblem(d); !problem.empty()) throw MujocoError(problem);
}

SimSnapshot SimSnapshot::capture(const mjModel* m, const mjData* d) {
  SimSnapshot s;
  s.time = d->time;
  copyOut(s.qpos, d->qpos, m->nq);
  copyOut(s.qvel, d->qvel, m->nv);
  copyOut(s.act, d->act, m->na);
  copyOut(s.ctrl, d->ctrl, m->nu);
  copyOut(s.qacc_warmstart, d->qacc_warmstart, m->nv);
  copyOut(s.qfrc_applied, d->qfrc_applied, m->nv);
  copyOut(s.xfrc_applied, d->xfrc_applied, 6 * m->nbody);
  copyOut(s.mocap_pos, d->mocap_pos, 3 * m->nmocap);
  copyOut(s.mocap_quat, d->mocap_quat, 4 * m->nmocap);
  return s;
}

void SimSnapshot::restore(const mjModel* m, mjData* d) const {
  d->time = time;
  copyIn(d->qpos, qpos, m->nq, "qpos");
  copyIn(d->qvel, qvel, m->nv, "qvel");
  copyIn(d->act, act, m->na, "act");
  copyIn(d->ctrl, ctrl, m->nu, "ctrl");
  copyIn(d->qacc_warmstart, qacc_warmstart, m->nv, "qacc_warmstart");
  copyIn(d->qfrc_applied, qfrc_applied, m->nv, "qfrc_applied");
  copyIn(d->xfrc_applied, xfrc_applied, 6 * m->nbody, "xfrc_applied");
  copyIn(d->mocap_pos, mocap_pos, 3 * m->nmocap, "mocap_pos");
  copyIn(d->mocap_quat, mocap_quat, 4 * m->nmocap, "mocap_quat");
}

int requireId(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw MujocoError("model has no element named '" + name + "'");
  return id;
}

MjDataPtr makeDataFor(const mjModel* m) {
  MjDataPtr d;
  mujocoCall(nullptr, "mj_makeData", [&] { d.reset(mj_makeData(m)); });
  if (!d) throw MujocoError("mj_makeData failed");
  return d;
}

}  // namespace kdrrf
