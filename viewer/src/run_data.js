// The data the kdrrf binary embeds in the page ("kdrrf-viewer/1", written by
// src/kdrrf/viz/viewer_page.cpp): read once, with accessors for one frame of the trajectory and
// for the state between two frames.

export const FORMAT = 'kdrrf-viewer/1';

export function readRunData(doc = document) {
  const element = doc.getElementById('kdrrf-data');
  if (!element) throw new Error('the page holds no run data (no #kdrrf-data element)');
  const data = JSON.parse(element.textContent);
  if (data.format !== FORMAT) throw new Error(`run data of format "${data.format}", expected "${FORMAT}"`);
  return new RunData(data);
}

function wrapAngle(a) {
  return a - 2 * Math.PI * Math.round(a / (2 * Math.PI));
}

export class RunData {
  constructor(data) {
    this.raw = data;
    this.run = data.run;
    this.frames = data.frames;
    this.count = data.frames.t.length;
    this.numJoints = data.frames.num_joints;
    this.numObjects = data.objects.length;
    this.cycles = data.cycles;
    this.cycleIndex = new Map(data.cycles.map((c, i) => [c.cycle, i]));
  }

  time(k) {
    return this.frames.t[k];
  }

  duration() {
    return this.count > 0 ? this.frames.t[this.count - 1] : 0;
  }

  // The labels of frame k: what the page shows as text.
  labels(k) {
    const f = this.frames;
    return {
      time: f.t[k],
      phase: this.raw.phases[f.phase[k]],
      cycle: f.cycle[k],
      action: f.action[k],
      heuristic: f.heuristic[k],
    };
  }

  // The last frame at or before time t (0 before the first frame).
  frameAt(t) {
    const times = this.frames.t;
    let lo = 0;
    let hi = this.count - 1;
    if (hi < 0 || t <= times[0]) return 0;
    if (t >= times[hi]) return hi;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (times[mid] <= t) lo = mid;
      else hi = mid;
    }
    return lo;
  }

  // Joint angles and object poses at time t, linear between the two frames around it; yaw is
  // interpolated the short way round.
  stateAt(t, joints, objects) {
    const k = this.frameAt(t);
    const next = Math.min(k + 1, this.count - 1);
    const t0 = this.frames.t[k];
    const t1 = this.frames.t[next];
    const s = next > k && t1 > t0 ? Math.min(1, Math.max(0, (t - t0) / (t1 - t0))) : 0;
    const r = this.frames.robot;
    const nj = this.numJoints;
    for (let j = 0; j < nj; ++j) joints[j] = r[k * nj + j] + s * (r[next * nj + j] - r[k * nj + j]);
    const o = this.frames.objects;
    const no = this.numObjects;
    for (let i = 0; i < no; ++i) {
      const a = (k * no + i) * 3;
      const b = (next * no + i) * 3;
      objects[i * 3] = o[a] + s * (o[b] - o[a]);
      objects[i * 3 + 1] = o[a + 1] + s * (o[b + 1] - o[a + 1]);
      objects[i * 3 + 2] = o[a + 2] + s * wrapAngle(o[b + 2] - o[a + 2]);
    }
    return k;
  }

  tcp(k) {
    return this.frames.tcp.slice(k * 4, k * 4 + 4);
  }

  // The cycle record of a cycle number, or null.
  cycle(number) {
    const i = this.cycleIndex.get(number);
    return i === undefined ? null : this.cycles[i];
  }
}

// A heuristic value as the page prints it: 4 significant digits, "n/a" when the run had none.
export function formatHeuristic(h) {
  if (h === null || h === undefined || !Number.isFinite(h)) return 'n/a';
  return Math.abs(h) >= 1e4 || (h !== 0 && Math.abs(h) < 1e-3) ? h.toExponential(3) : h.toPrecision(4);
}

export function formatTime(t) {
  return `${t.toFixed(2)} s`;
}
