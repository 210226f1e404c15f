// The page's panels: run summary and legend (top left), the readout of the current frame (top
// right) and the playback controls (bottom). Plain DOM; main.js wires the events.
import { classColor, cssColor, palette, treeColor } from './palette.js';

export const kSpeeds = [0.25, 0.5, 1, 2, 4, 8];

function el(tag, attributes = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attributes)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function legendItem(color, label, shape = '') {
  const swatch = el('span', { class: `swatch ${shape}` });
  swatch.style.background = cssColor(color);
  return el('li', {}, swatch, label);
}

function legend(data) {
  const items = [];
  const classes = [...new Set(data.objects.filter((o) => !o.target).map((o) => o.class))].sort((a, b) => a - b);
  const byClass = classes.length > 1 || data.run.task.startsWith('sorting');
  for (const k of classes) items.push(legendItem(classColor(k), byClass ? `Class ${k}` : 'Object'));
  if (data.objects.some((o) => o.target)) items.push(legendItem(palette.target, 'Target'));
  if (data.obstacles.length > 0) items.push(legendItem(palette.obstacle, 'Obstacle'));
  if (data.goal_circle) items.push(legendItem(palette.target, 'Goal of the target', 'disc'));
  if (data.goal_regions.length > 0) items.push(legendItem(classColor(data.goal_regions[0].class), 'Goal region'));
  items.push(legendItem(palette.tcp, 'Tool centre point', 'disc'));
  if (data.cycles.some((c) => c.forest)) {
    items.push(legendItem(treeColor(0), 'Forest (per tree)', 'line'));
    items.push(legendItem(palette.chosenBranch, 'Chosen branch', 'line'));
  }
  return el('ul', { id: 'legend' }, ...items);
}

export function buildPage(data) {
  const run = data.run;
  const view = el('div', { id: 'view' });

  const outcome = el('span', {
    class: run.success ? 'outcome-success' : 'outcome-failure',
    text: run.success ? 'success' : `failure (${run.outcome})`,
  });
  const sub = el(
    'p',
    { class: 'sub' },
    `${run.planner} on ${run.task} \u00b7 seed ${run.seed} \u00b7 `,
    outcome,
    el('br'),
    `${run.num_actions} actions \u00b7 ${run.num_transit_motions} transit motions \u00b7 ${run.num_cycles} cycles`,
  );
  const info = el('section', { id: 'info', class: 'panel' }, el('h1', { text: run.scene }), sub, legend(data));

  const value = (id, text = '\u2013') => el('dd', { id, text });
  const readout = el(
    'dl',
    { id: 'readout', class: 'panel' },
    el('dt', { text: 'Time' }),
    value('time'),
    el('dt', { text: 'Phase' }),
    value('phase'),
    el('dt', { text: 'Cycle' }),
    el('dd', {}, el('span', { id: 'cycle', text: '\u2013' }), el('span', { class: 'of', text: ` / ${run.num_cycles}` })),
    el('dt', { text: 'Action' }),
    el('dd', {}, el('span', { id: 'action', text: '\u2013' }), el('span', { class: 'of', text: ` / ${run.num_actions}` })),
    el('dt', { text: 'Heuristic' }),
    value('heuristic'),
  );

  const play = el('button', { id: 'play', type: 'button', title: 'Play / pause (space)', text: '\u25b6 Play' });
  const scrubber = el('input', {
    id: 'scrubber',
    type: 'range',
    min: '0',
    max: String(Math.max(0, data.frames.t.length - 1)),
    step: '1',
    value: '0',
    'aria-label': 'Frame',
  });
  const speed = el('select', { id: 'speed', 'aria-label': 'Playback speed' });
  for (const s of kSpeeds) speed.append(el('option', { value: String(s), text: `${s}\u00d7` }));
  speed.value = '1';
  const forest = el('button', {
    id: 'forest-toggle',
    type: 'button',
    'aria-pressed': 'false',
    title: 'Show the planning forest of the current cycle (f)',
    text: 'Forest',
  });
  const forestInfo = el('span', { id: 'forest-info' });
  const controlItems = [play, scrubber, el('label', {}, 'Speed', speed), forest, forestInfo];
  // The camera's view of the latest observation (kdrrf view --camera), with a toggle (key c).
  let camera = null;
  let cameraImage = null;
  let cameraCaption = null;
  if (data.camera) {
    camera = el('button', {
      id: 'camera-toggle',
      type: 'button',
      'aria-pressed': 'true',
      title: "Show the camera's view of the latest observation (c)",
      text: 'Camera',
    });
    controlItems.push(camera);
    cameraImage = el('img', {
      id: 'camera-image',
      alt: 'The camera view of the latest observation',
      width: String(data.camera.width),
      height: String(data.camera.height),
    });
    cameraCaption = el('p', { id: 'camera-caption', text: '\u2013' });
  }
  const controls = el('div', { id: 'controls', class: 'panel' }, ...controlItems);
  document.body.append(view, info, readout, controls);
  let cameraPanel = null;
  if (data.camera) {
    cameraPanel = el('figure', { id: 'camera', class: 'panel' }, cameraImage, cameraCaption);
    cameraPanel.style.width = `${data.camera.width}px`;
    document.body.append(cameraPanel);
  }
  return {
    camera,
    cameraPanel,
    cameraImage,
    cameraCaption,
    view,
    play,
    scrubber,
    speed,
    forest,
    forestInfo,
    time: document.getElementById('time'),
    phase: document.getElementById('phase'),
    cycle: document.getElementById('cycle'),
    action: document.getElementById('action'),
    heuristic: document.getElementById('heuristic'),
  };
}

// Shown instead of the view when the page cannot start (no WebGL, broken data).
export function showError(message) {
  let box = document.getElementById('error');
  if (!box) {
    box = el('div', { id: 'error' });
    document.body.append(box);
  }
  box.textContent = `The replay cannot be shown: ${message}`;
  document.body.dataset.error = 'true';
}
