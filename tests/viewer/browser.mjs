// What the browser tests of the replay page share (viewer.test.mjs, camera.test.mjs): the paths
// CTest passes, headless Chromium (Debian's, driven by playwright-core), pages that record their
// errors, and a few read-outs.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

export function required(name) {
  const value = process.env[name];
  if (!value) throw new Error(`${name} is not set: run this test through ctest (Viewer.*)`);
  return value;
}

export const kdrrf = required('KDRRF_BINARY');
export const sourceDir = required('KDRRF_SOURCE_DIR');
export const buildDir = required('KDRRF_BUILD_DIR');
const nodeModules = required('KDRRF_VIEWER_NODE_MODULES');
const chromiumPath = process.env.KDRRF_CHROMIUM || '/usr/bin/chromium';
// playwright-core is installed in the build tree by the build's `npm ci` (viewer/package-lock.json).
const { chromium } = createRequire(path.join(nodeModules, 'index.js'))('playwright-core');

// Without the background-networking flags Chromium waits on a network that is not there; WebGL
// runs on SwiftShader, Chromium's software renderer, as there is no GPU.
const kChromiumArgs = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--use-angle=swiftshader',
  '--enable-unsafe-swiftshader',
];

export function launchBrowser() {
  return chromium.launch({ executablePath: chromiumPath, args: kChromiumArgs, timeout: 60_000 });
}

// A page that records its console errors and uncaught exceptions, once the replay has drawn.
export async function openPage(browser, url) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`page error: ${e.message}`));
  await page.goto(url);
  await page.waitForSelector('body[data-ready="true"]', { timeout: 60_000 });
  return { page, errors };
}

export const text = (page, id) => page.$eval(`#${id}`, (e) => e.textContent);

export async function scrubTo(page, k) {
  await page.$eval(
    '#scrubber',
    (e, value) => {
      e.value = String(value);
      e.dispatchEvent(new Event('input', { bubbles: true }));
    },
    k,
  );
}

// A fresh <build>/<dirName>/ with a run of the example relocating scene planned by kdRRF
// (`kdrrf plan` with planArgs added) and its replay page (`kdrrf view` with viewArgs added).
export function prepareRun(dirName, planArgs, viewArgs = []) {
  const workDir = path.join(buildDir, dirName);
  const runPath = path.join(workDir, 'run.json');
  const pagePath = path.join(workDir, 'run.html');
  fs.rmSync(workDir, { recursive: true, force: true });
  fs.mkdirSync(workDir, { recursive: true });
  const scene = path.join(sourceDir, 'scenes', 'example-relocating.yaml');
  const plan = ['plan', scene, '--planner', 'kdrrf', ...planArgs, '-o', runPath];
  process.stdout.write(execFileSync(kdrrf, plan, { encoding: 'utf8', timeout: 300_000 }));
  const run = JSON.parse(fs.readFileSync(runPath, 'utf8'));
  const view = ['view', runPath, '-o', pagePath, ...viewArgs];
  process.stdout.write(execFileSync(kdrrf, view, { encoding: 'utf8', timeout: 300_000 }));
  return { workDir, runPath, pagePath, run };
}
