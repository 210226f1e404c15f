// The replay page's camera view in a real browser (CTest: Viewer.BrowserCameraReplay, label gl, as
// the run and the pictures are rendered with Mesa): a kdRRF run of the example scene perceived by
// camera, `kdrrf view --camera` embeds one picture per observation, and the page shows the picture
// of the latest observation at the clock: the start's at frame 0, the last one at the last frame,
// with the run file's detection count, and hides it with the Camera toggle (key c).
// A screenshot is left in <build>/viewer-camera-test/ for a look.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { kdrrf, launchBrowser, openPage, prepareRun, scrubTo, sourceDir, text } from './browser.mjs';

let workDir;
let pagePath;
let run;
let browser;

before(async () => {
  ({ workDir, pagePath, run } = prepareRun(
    'viewer-camera-test',
    ['--budget', '30', '--perception', 'camera'],
    ['--camera', '--camera-width', '320'],
  ));
  browser = await launchBrowser();
});

after(async () => {
  if (browser) await browser.close();
});

test('the replay page shows the camera picture of the latest observation', async () => {
  const { page, errors } = await openPage(browser, `file://${pagePath}`);
  const observations = run.perception.observations;
  assert.ok(observations.length >= 2, `the run has ${observations.length} observations`);
  const detected = (o) => o.detected.filter(Boolean).length;

  // Frame 0: the start's picture, shown, at the width asked for.
  assert.equal(await page.$eval('#camera', (e) => getComputedStyle(e).display), 'block');
  assert.deepEqual(await page.evaluate(() => window.kdrrfViewer.cameraView()), { index: 0, cycle: -1 });
  assert.match(await text(page, 'camera-caption'), new RegExp(`start .*: ${detected(observations[0])} of ${observations[0].detected.length} tags`));
  await page.waitForFunction(() => document.getElementById('camera-image').complete);
  assert.equal(await page.$eval('#camera-image', (e) => e.naturalWidth), 320);

  // The last frame: the last observation's picture and count.
  const last = run.trajectory.length - 1;
  await scrubTo(page, last);
  const final = observations[observations.length - 1];
  assert.deepEqual(await page.evaluate(() => window.kdrrfViewer.cameraView()), {
    index: observations.length - 1,
    cycle: final.cycle,
  });
  assert.match(await text(page, 'camera-caption'), new RegExp(`after cycle ${final.cycle} .*: ${detected(final)} of`));
  await page.screenshot({ path: path.join(workDir, 'camera.png') });

  // The toggle hides the panel and shows it again.
  await page.keyboard.press('c');
  assert.equal(await page.$eval('#camera', (e) => getComputedStyle(e).display), 'none');
  await page.click('#camera-toggle');
  assert.equal(await page.$eval('#camera', (e) => getComputedStyle(e).display), 'block');
  assert.deepEqual(errors, []);
  await page.close();
});

test('kdrrf view --camera on a run without a camera names the reason', () => {
  const plain = path.join(workDir, 'plain.json');
  const scene = path.join(sourceDir, 'scenes', 'example-relocating.yaml');
  execFileSync(kdrrf, ['plan', scene, '--planner', 'kdrrf', '--budget', '5', '-o', plain], { encoding: 'utf8', timeout: 300_000 });
  assert.throws(
    () => execFileSync(kdrrf, ['view', plain, '-o', path.join(workDir, 'plain.html'), '--camera'], { encoding: 'utf8', stdio: 'pipe' }),
    (e) => /plain\.json.*--perception camera/.test(String(e.stderr)),
  );
  assert.equal(fs.existsSync(path.join(workDir, 'plain.html')), false);
});
