#include "kdrrf/model/mujoco_support.h"

#include <cstdio>
#include <cstring>
#include <mutex>

namespace kdrrf {
namespace {

// MuJoCo calls this instead of printing "Press Enter to exit" and calling exit(). MuJoCo's C code
// is built with unwind tables on x86_64/aarch64, so the exception reaches our caller.
void throwOnMujocoError(const char* msg) { throw MujocoError(std::string("MuJoCo error: ") + msg); }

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
    mju_user_error = throwOnMujocoError;
    mju_user_warning = logMujocoWarning;
  });
}

MjModelPtr loadModelFromXml(const std::string& xml, const std::string& name) {
  installMujocoHandlers();
  // mjVFS holds 2000 file names of 1000 bytes: far too big for the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "kdrrf_model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0)
    throw MujocoError("cannot create the in-memory MJCF file for " + name);
  const int index = mj_findFileVFS(vfs.get(), file);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());

  char error[1024] = {0};
  mjModel* m = mj_loadXML(file, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (!m) throw MujocoError(name + ": MJCF does not compile: " + error);
  return MjModelPtr(m);
}

void checkSimulationWarnings(const mjData* d) {
  if (d->warning[mjWARN_CONTACTFULL].number > 0)
    throw MujocoError("contact buffer full (nconmax): contacts would be dropped");
  if (d->warning[mjWARN_CNSTRFULL].number > 0)
    throw MujocoError("constraint buffer full (njmax): constraints would be dropped");
  if (d->warning[mjWARN_BADQPOS].number > 0 || d->warning[mjWARN_BADQVEL].number > 0 ||
      d->warning[mjWARN_BADQACC].number > 0)
    throw MujocoError("simulation diverged (bad number in qpos, qvel or qacc)");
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

}  // namespace kdrrf
