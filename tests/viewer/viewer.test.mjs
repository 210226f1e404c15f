// The replay page in a real browser (run by CTest as Viewer.BrowserReplay): a real kdRRF run on
// the example scene with its forests recorded, `kdrrf view` writes its page, and headless Chromium
// (Debian's, driven by playwright-core) opens it from file:// and checks that it starts without
// errors, draws the scene (many colours, the yellow target), that the arm's forward kinematics in
// the page lands on the tool centre point MuJoCo recorded, that scrubbing to the end shows the run's
// action count and final heuristic, and that playing, the speed choice and the forest overlay work.
// A second test serves the page with `kdrrf view --serve` and loads it over HTTP.
// Screenshots are left in <build>/viewer-test/ for a look.
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { kdrrf, launchBrowser, openPage as openIn, prepareRun, scrubTo, text } from './browser.mjs';

let workDir;
let runPath;
let pagePath;
let run;
let browser;

before(async () => {
  ({ workDir, runPath, pagePath, run } = prepareRun('viewer-test', ['--budget', '60', '--param', 'record_forest=true']));
  browser = await launchBrowser();
});

after(async () => {
  if (browser) await browser.close();
});

const openPage = (url) => openIn(browser, url);

// The WebGL canvas as drawn: distinct colours (5 bits per channel), how many pixels are the
// target's yellow, and a checksum to tell two pictures apart.
function canvasStats(page) {
  return page.evaluate(() => {
    window.kdrrfViewer.render();
    const canvas = document.querySelector('#view canvas');
    const gl = canvas.getContext('webgl2') || canvas.getContext('webgl');
    const w = gl.drawingBufferWidth;
    const h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const colours = new Set();
    let yellow = 0;
    let checksum = 0;
    for (let i = 0; i < px.length; i += 4) {
      const [r, g, b] = [px[i], px[i + 1], px[i + 2]];
      colours.add(((r >> 3) << 10) | ((g >> 3) << 5) | (b >> 3));
      if (r > 190 && g > 150 && b < 90 && r - b > 120) ++yellow;
      checksum = (checksum * 31 + r + 7 * g + 13 * b) >>> 0;
    }
    // Pixels that differ from the previous call's picture (the same size), for what an overlay drew.
    const previous = window.kdrrfTestPixels;
    let changed = 0;
    if (previous && previous.length === px.length)
      for (let i = 0; i < px.length; i += 4)
        if (px[i] !== previous[i] || px[i + 1] !== previous[i + 1] || px[i + 2] !== previous[i + 2]) ++changed;
    window.kdrrfTestPixels = px;
    return { w, h, distinct: colours.size, yellow, changed, checksum };
  });
}

function assertTcpMatches(tcp, where) {
  const [fk, recorded] = tcp;
  assert.ok(fk, `${where}: the page has no tool centre point`);
  const d = Math.hypot(fk[0] - recorded[0], fk[1] - recorded[1], fk[2] - recorded[2]);
  assert.ok(d < 1e-3, `${where}: forward kinematics in the page puts the tool ${d} m from MuJoCo's (${fk} vs ${recorded})`);
}

test('the replay page draws the run, scrubs, plays and shows the forest', async () => {
  const { page, errors } = await openPage(`file://${pagePath}`);
  const frames = run.trajectory;
  assert.equal(await page.evaluate(() => window.kdrrfViewer.frameCount), frames.length);

  // The first frame: the scene is drawn, the target visible, the arm where MuJoCo had it.
  const start = await canvasStats(page);
  assert.ok(start.w >= 1000 && start.h >= 600, `canvas ${start.w} x ${start.h}`);
  assert.ok(start.distinct > 200, `only ${start.distinct} distinct colours: is the canvas blank?`);
  assert.ok(start.yellow > 100, `only ${start.yellow} yellow pixels: where is the target?`);
  assert.equal(Number(await text(page, 'action')), 0);
  assert.equal(Number(await text(page, 'cycle')), frames[0].cycle);
  assertTcpMatches(await page.evaluate(() => [window.kdrrfViewer.tcpFromKinematics(), window.kdrrfViewer.recordedTcp()]), 'frame 0');
  await page.screenshot({ path: path.join(workDir, 'replay-start.png') });

  // Scrubbed to the end: the run's totals.
  const last = frames.length - 1;
  await scrubTo(page, last);
  assert.equal(await page.evaluate(() => window.kdrrfViewer.frame()), last);
  assert.equal(Number(await text(page, 'action')), run.num_actions);
  assert.equal(Number(await text(page, 'cycle')), frames[last].cycle);
  const heuristic = Number.parseFloat(await text(page, 'heuristic'));
  assert.ok(
    Math.abs(heuristic - run.heuristic_final) <= 1e-3 * Math.max(1, Math.abs(run.heuristic_final)),
    `#heuristic shows ${heuristic}, the run ended at ${run.heuristic_final}`,
  );
  assert.ok(Math.abs(Number.parseFloat(await text(page, 'time')) - frames[last].t) < 0.01);
  assertTcpMatches(await page.evaluate(() => [window.kdrrfViewer.tcpFromKinematics(), window.kdrrfViewer.recordedTcp()]), 'last frame');
  await page.screenshot({ path: path.join(workDir, 'replay-final.png') });

  // Mid-run, in a cycle with a recorded forest: the overlay toggles and draws.
  const withForest = run.cycles.filter((c) => c.forest_snapshot && c.forest_snapshot.node_xy.length > 20);
  assert.ok(withForest.length > 0, 'the run recorded no forest with more than 20 nodes');
  const cycle = withForest[0].cycle;
  const k = frames.findIndex((f) => f.cycle === cycle && f.phase !== 'start');
  await scrubTo(page, k);
  assertTcpMatches(await page.evaluate(() => [window.kdrrfViewer.tcpFromKinematics(), window.kdrrfViewer.recordedTcp()]), `frame ${k}`);
  assert.equal(await page.getAttribute('body', 'data-forest'), 'off');
  const without = await canvasStats(page);
  await page.click('#forest-toggle');
  assert.equal(await page.getAttribute('body', 'data-forest'), 'on');
  assert.equal(await page.getAttribute('#forest-toggle', 'aria-pressed'), 'true');
  assert.match(await text(page, 'forest-info'), new RegExp(`cycle ${cycle}: ${withForest[0].forest_snapshot.node_xy.length} nodes`));
  const withOverlay = await canvasStats(page);
  assert.notEqual(withOverlay.checksum, without.checksum, 'the forest overlay changed nothing on the canvas');
  // The overlay itself: an edge per non-root node, a ring per root, the chosen branch's tube, and
  // the pixels it covers on the canvas.
  const snapshot = withForest[0].forest_snapshot;
  const roots = snapshot.parent.filter((p) => p < 0).length;
  const drawn = await page.evaluate(() => window.kdrrfViewer.forestDrawn());
  assert.equal(drawn.edges, snapshot.parent.length - roots, 'forest edges drawn');
  assert.equal(drawn.nodes, snapshot.parent.length - roots, 'forest nodes drawn');
  assert.equal(drawn.roots, roots, 'forest roots drawn');
  assert.equal(drawn.branch, snapshot.chosen_branch.length >= 2 ? 1 : 0, 'chosen branch drawn');
  assert.ok(withOverlay.changed > 10 * drawn.edges, `the overlay of ${drawn.edges} edges changed ${withOverlay.changed} pixels`);
  await page.screenshot({ path: path.join(workDir, 'replay-forest.png') });
  await page.click('#forest-toggle');
  assert.equal(await page.getAttribute('body', 'data-forest'), 'off');
  assert.equal((await canvasStats(page)).checksum, without.checksum, 'the forest overlay did not go away');
  assert.deepEqual(await page.evaluate(() => window.kdrrfViewer.forestDrawn()), { edges: 0, nodes: 0, roots: 0, branch: 0 });

  // Playing moves on, pausing stops; at 4x the clock runs 4 s of the run per second of animation
  // frames (it follows their time stamps, however slowly software WebGL draws).
  await scrubTo(page, 0);
  await page.click('#play');
  assert.equal(await page.getAttribute('body', 'data-playing'), 'true');
  await page.waitForFunction(() => window.kdrrfViewer.frame() > 0, null, { timeout: 10_000 });
  await page.click('#play');
  assert.equal(await page.getAttribute('body', 'data-playing'), 'false');
  const paused = await page.evaluate(() => window.kdrrfViewer.frame());
  await page.waitForTimeout(300);
  assert.equal(await page.evaluate(() => window.kdrrfViewer.frame()), paused);
  await scrubTo(page, 0);
  const speeds = await page.$$eval('#speed option', (options) => options.map((o) => o.value));
  assert.deepEqual(speeds, ['0.25', '0.5', '1', '2', '4', '8']);
  await page.selectOption('#speed', '4');
  await page.click('#play');
  // The clock's advance over at least a second of animation frames, per second of those frames.
  const rate = await page.evaluate(
    () =>
      new Promise((resolve) => {
        const viewer = window.kdrrfViewer;
        let first = null;
        const check = () => {
          const c = viewer.clock();
          if (c.at !== null && first === null) first = c;
          if (first !== null && c.at === null) resolve(null);  // stopped: the end came too soon
          else if (first !== null && c.at - first.at > 1000) resolve((c.time - first.time) / ((c.at - first.at) / 1000));
          else requestAnimationFrame(check);
        };
        requestAnimationFrame(check);
      }),
  );
  await page.click('#play');
  assert.ok(rate !== null && Math.abs(rate - 4) < 0.02, `at 4x the clock ran ${rate} s of the run per second`);

  assert.deepEqual(errors, []);
  await page.close();
});

function get(url) {
  return new Promise((resolve, reject) => {
    http
      .get(url, (res) => {
        let body = '';
        res.setEncoding('utf8');
        res.on('data', (chunk) => (body += chunk));
        res.on('end', () => resolve({ status: res.statusCode, type: res.headers['content-type'], body }));
      })
      .on('error', reject);
  });
}

test('kdrrf view --serve serves the page on 127.0.0.1 until SIGINT', async () => {
  const server = spawn(kdrrf, ['view', runPath, '--serve', '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
  const exited = new Promise((resolve) => server.on('exit', (code, signal) => resolve({ code, signal })));
  try {
    const url = await new Promise((resolve, reject) => {
      let out = '';
      const timer = setTimeout(() => reject(new Error(`no URL printed within 30 s: ${out}`)), 30_000);
      server.stdout.setEncoding('utf8');
      server.stdout.on('data', (chunk) => {
        out += chunk;
        const m = out.match(/http:\/\/127\.0\.0\.1:\d+\//);
        if (m) {
          clearTimeout(timer);
          resolve(m[0]);
        }
      });
      server.on('exit', () => reject(new Error(`the server exited: ${out}`)));
    });
    const page = await get(url);
    assert.equal(page.status, 200);
    assert.match(page.type, /^text\/html/);
    assert.equal(page.body, fs.readFileSync(pagePath, 'utf8'));
    assert.equal((await get(`${url}missing.js`)).status, 404);

    const { page: tab, errors } = await openPage(url);
    assert.equal(Number(await text(tab, 'action')), 0);
    assert.deepEqual(errors, []);
    await tab.close();
  } finally {
    server.kill('SIGINT');
  }
  assert.deepEqual(await exited, { code: 0, signal: null });
});
