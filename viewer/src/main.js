// The replay page of a kdrrf run: reads the run data embedded in the page, builds the 3-D scene
// (table, obstacles, goals, objects, the arm from its kinematic tree) and plays the recorded
// trajectory with play/pause, a frame scrubber, a speed choice and an overlay of the planning
// forest. window.kdrrfViewer exposes a few read-outs for tests (tests/viewer/viewer.test.mjs).
import { Color, Fog, PCFShadowMap, PerspectiveCamera, Scene, SRGBColorSpace, WebGLRenderer } from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

import { Arm } from './arm.js';
import { ForestOverlay } from './forest_overlay.js';
import { buildPage, showError } from './page_ui.js';
import { palette } from './palette.js';
import { formatHeuristic, formatTime, readRunData } from './run_data.js';
import css from './style.css';
import { buildLights, buildStatic, Objects, tcpMarker } from './table_scene.js';

function start() {
  const style = document.createElement('style');
  style.textContent = css;
  document.head.append(style);

  const run = readRunData();
  const data = run.raw;
  document.title = `${data.run.scene} \u2014 kdrrf replay`;
  const ui = buildPage(data);

  // Renderer and camera; the world is MuJoCo's, z up, in metres.
  const renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.outputColorSpace = SRGBColorSpace;
  renderer.shadowMap.enabled = true;
  renderer.shadowMap.type = PCFShadowMap;
  ui.view.append(renderer.domElement);

  const scene = new Scene();
  scene.background = new Color(palette.background);
  scene.fog = new Fog(palette.background, 3.5, 9);  // the floor fades into the background
  const [cx, cy] = data.table.center;
  const camera = new PerspectiveCamera(40, 1, 0.01, 50);
  camera.up.set(0, 0, 1);
  camera.position.set(cx + 1.15, cy - 1.45, 1.2);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(cx - 0.15, cy, 0.02);
  controls.enableDamping = false;
  controls.maxPolarAngle = Math.PI * 0.49;  // stay above the floor
  controls.update();

  buildLights(scene, data);
  scene.add(buildStatic(data));
  const objects = new Objects(data);
  const arm = new Arm(data.robot);
  const tcp = tcpMarker();
  const forest = new ForestOverlay(run);
  scene.add(objects.group, arm.root, tcp, forest.group);

  // Playback: a clock in executed seconds; the frame shown is the last one at or before it, the
  // arm and objects are interpolated between frames.
  const joints = new Float64Array(run.numJoints);
  const poses = new Float64Array(run.numObjects * 3);
  const state = { time: 0, frame: 0, playing: false, speed: 1, forest: false, camera: !!data.camera, view: -1 };
  let needsRender = true;
  let lastTick = null;

  function showTime(t) {
    state.time = Math.min(Math.max(t, 0), run.duration());
    const k = run.count > 0 ? run.stateAt(state.time, joints, poses) : 0;
    state.frame = k;
    if (run.count > 0) {
      arm.setJoints(joints);
      objects.setPoses(poses);
      const p = run.tcp(k);
      tcp.position.set(p[0], p[1], p[2]);
      const labels = run.labels(k);
      ui.time.textContent = formatTime(state.time);
      ui.phase.textContent = labels.phase;
      ui.cycle.textContent = String(labels.cycle);
      ui.action.textContent = String(labels.action);
      ui.heuristic.textContent = formatHeuristic(labels.heuristic);
      updateForest(labels.cycle);
    }
    updateCamera();
    ui.scrubber.value = String(k);
    document.body.dataset.frame = String(k);
    needsRender = true;
  }

  function updateForest(cycle) {
    const nodes = forest.update(cycle);
    if (!forest.available()) ui.forestInfo.textContent = 'no forest recorded';
    else if (!state.forest) ui.forestInfo.textContent = '';
    else ui.forestInfo.textContent = nodes > 0 ? `cycle ${cycle}: ${nodes} nodes` : `cycle ${cycle}: no forest`;
  }

  // The picture of the last observation at or before the clock (observations follow a cycle's
  // execution; the first one is the start).
  function updateCamera() {
    if (!data.camera) return;
    const views = data.camera.views;
    let k = -1;
    while (k + 1 < views.length && views[k + 1].t <= state.time + 1e-9) k += 1;
    if (k === state.view) return;
    state.view = k;
    if (k < 0) {
      ui.cameraImage.removeAttribute('src');
      ui.cameraCaption.textContent = 'no observation yet';
    } else {
      const v = views[k];
      ui.cameraImage.src = `data:image/png;base64,${v.png}`;
      const when = v.cycle < 0 ? 'start' : `after cycle ${v.cycle}`;
      ui.cameraCaption.textContent = `camera, ${when} (t = ${formatTime(v.t)}): ${v.detected} of ${v.of} tags`;
    }
    document.body.dataset.cameraView = String(k);
  }

  function setCamera(on) {
    state.camera = on && !!data.camera;
    if (ui.camera) ui.camera.setAttribute('aria-pressed', String(state.camera));
    document.body.dataset.camera = state.camera ? 'on' : 'off';
  }

  function setForest(on) {
    state.forest = on && forest.available();
    forest.setEnabled(state.forest);
    ui.forest.setAttribute('aria-pressed', String(state.forest));
    document.body.dataset.forest = state.forest ? 'on' : 'off';
    showTime(state.time);
  }

  function setPlaying(on) {
    if (on && state.frame >= run.count - 1) showTime(0);  // play again from the start
    state.playing = on && run.count > 1;
    lastTick = null;
    ui.play.textContent = state.playing ? '\u275a\u275a Pause' : '\u25b6 Play';
    document.body.dataset.playing = String(state.playing);
    needsRender = true;
  }

  ui.play.addEventListener('click', () => setPlaying(!state.playing));
  ui.scrubber.addEventListener('input', () => {
    setPlaying(false);
    showTime(run.time(Number(ui.scrubber.value)));
  });
  ui.speed.addEventListener('change', () => {
    state.speed = Number(ui.speed.value);
  });
  ui.forest.disabled = !forest.available();
  ui.forest.addEventListener('click', () => setForest(!state.forest));
  if (ui.camera) ui.camera.addEventListener('click', () => setCamera(!state.camera));
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.key === ' ' && e.target instanceof HTMLButtonElement) return;  // the button clicks itself
    if (e.key === ' ') {
      setPlaying(!state.playing);
      e.preventDefault();
    } else if (e.key === 'f') {
      setForest(!state.forest);
    } else if (e.key === 'c') {
      setCamera(!state.camera);
    } else if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      setPlaying(false);
      const k = Math.min(Math.max(state.frame + (e.key === 'ArrowRight' ? 1 : -1), 0), run.count - 1);
      showTime(run.time(k));
    }
  });
  controls.addEventListener('change', () => {
    needsRender = true;
  });

  function resize() {
    const w = ui.view.clientWidth || window.innerWidth;
    const h = ui.view.clientHeight || window.innerHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    needsRender = true;
  }
  window.addEventListener('resize', resize);
  resize();

  // One loop: advance the clock while playing, draw when something changed.
  renderer.setAnimationLoop((now) => {
    if (state.playing) {
      if (lastTick !== null) {
        showTime(state.time + ((now - lastTick) / 1000) * state.speed);
        if (state.time >= run.duration()) setPlaying(false);
      }
      lastTick = now;
    }
    if (needsRender) {
      renderer.render(scene, camera);
      needsRender = false;
      document.body.dataset.ready = 'true';
    }
  });

  setCamera(state.camera);
  setForest(false);
  showTime(0);

  window.kdrrfViewer = {
    frameCount: run.count,
    frame: () => state.frame,
    // The playback clock (s of the run) and the animation-frame time (ms) it was last advanced at.
    clock: () => ({ time: state.time, at: lastTick }),
    seekFrame: (k) => {
      setPlaying(false);
      showTime(run.time(k));
    },
    // The tool centre point by the page's forward kinematics at the frame shown (exactly a
    // recorded frame after seekFrame), and the one MuJoCo recorded for that frame.
    tcpFromKinematics: () => arm.tcpWorld()?.toArray() ?? null,
    recordedTcp: () => run.tcp(state.frame).slice(0, 3),
    render: () => renderer.render(scene, camera),
    // What the forest overlay draws now (forest_overlay.js, drawn()).
    forestDrawn: () => forest.drawn(),
    // The camera picture shown: its index in data.camera.views (-1: none) and the observation's cycle.
    cameraView: () => (data.camera && state.view >= 0 ? { index: state.view, cycle: data.camera.views[state.view].cycle } : null),
  };
}

try {
  start();
} catch (e) {
  showError(e && e.message ? e.message : String(e));
  throw e;
}
