// Shared pieces of the browser tests: the Python of the repository, a `milabot twin` server, the
// fake robots, Debian's Chromium through playwright-core (never a downloaded browser), console
// error capture, and a check that a screenshot is not blank. Screenshots go to artifacts/twin/.

import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
export const REPO = path.resolve(here, '..', '..', '..');
export const ARTIFACTS = path.join(REPO, 'artifacts', 'twin');
export const PYTHON = process.env.MILABOT_PYTHON || path.join(REPO, '.venv', 'bin', 'python');
export const CHROMIUM = process.env.MILABOT_CHROMIUM || '/usr/bin/chromium';

export function tmpdir(prefix = 'milabot-twin-') {
  return fs.mkdtempSync(path.join(os.tmpdir(), prefix));
}

export function makePlan(dir) {
  const out = path.join(dir, 'plan.json');
  const r = spawnSync(PYTHON, [path.join(here, 'make_plan.py'), out], { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`make_plan.py failed: ${r.stderr}`);
  return out;
}

// Start a child process and resolve once `pattern` matched as many lines as `count`.
function startProcess(cmd, args, pattern, count = 1, timeoutMs = 20000) {
  return new Promise((resolve, reject) => {
    const child = spawn(cmd, args, { stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, PYTHONUNBUFFERED: '1' } });
    const found = [];
    let buffer = '', stderr = '';
    const timer = setTimeout(() => { child.kill(); reject(new Error(`${args.join(' ')}: no start line in ${timeoutMs} ms; ${stderr}`)); }, timeoutMs);
    child.stdout.on('data', (d) => {
      buffer += d;
      let nl;
      while ((nl = buffer.indexOf('\n')) >= 0) {
        const line = buffer.slice(0, nl);
        buffer = buffer.slice(nl + 1);
        const m = line.match(pattern);
        if (m) {
          found.push(m);
          if (found.length === count) { clearTimeout(timer); resolve({ child, found }); }
        }
      }
    });
    child.stderr.on('data', (d) => { stderr += d; });
    child.on('exit', (code) => {
      if (found.length < count) { clearTimeout(timer); reject(new Error(`${args.join(' ')} exited ${code}: ${stderr}`)); }
    });
  });
}

export async function startTwin(args = []) {
  const { child, found } = await startProcess(PYTHON, ['-m', 'milabot.cli', 'twin', '--port', '0', ...args], /^milabot twin: (http:\/\/\S+)$/);
  return { child, url: found[0][1], stop: () => child.kill('SIGTERM') };
}

export function writeKey(dir) {
  const file = path.join(dir, 'robot.key');
  fs.writeFileSync(file, Buffer.from(Array.from({ length: 32 }, (_, i) => (i * 7 + 3) & 255)).toString('hex') + '\n');
  return file;
}

export async function startFakeRobots(keyFile, ids, extra = []) {
  const args = [path.join(here, 'fake_robot.py'), '--key-file', keyFile, ...ids.flatMap((id) => ['--robot', id]), ...extra];
  const { child, found } = await startProcess(PYTHON, args, /^ROBOT (\S+) (ws:\/\/\S+)$/, ids.length);
  return { child, urls: found.map((m) => m[2]), stop: () => child.kill('SIGTERM') };
}

export async function launch() {
  const userDataDir = tmpdir('milabot-chromium-');
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  return { context, close: async () => { await context.close(); fs.rmSync(userDataDir, { recursive: true, force: true }); } };
}

// Open the page, collecting console errors and uncaught exceptions; wait until the twin is up.
export async function openTwin(context, url) {
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  await page.goto(url);
  await page.waitForSelector('body[data-ready="true"]', { timeout: 20000 });
  await page.waitForFunction(() => window.twin.view.frames > 2);
  return { page, errors };
}

// Save a screenshot to artifacts/twin/NAME.png and measure it in the browser: the share of pixels
// of the 3D view that differ from the background, and how many distinct colours it has.
export async function screenshot(page, name) {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  const file = path.join(ARTIFACTS, `${name}.png`);
  await page.screenshot({ path: file });
  // measured on the middle of the view, clear of the side panels, header and timeline
  const png = await page.screenshot({ clip: { x: 270, y: 50, width: 740, height: 660 } });
  const stats = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const bg = [0xee, 0xf1, 0xf4];
    let differ = 0;
    const colours = new Set();
    for (let i = 0; i < d.length; i += 16) {
      if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 30) differ++;
      colours.add((d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | (d[i + 2] >> 3));
    }
    return { differ: differ / (d.length / 16), colours: colours.size };
  }, png.toString('base64'));
  return { file, ...stats };
}

// The software robot, milabot-sim, built by CMake under MILABOT_BUILD_DIR (default build/): its
// path, or null when it is not built.
export function findSim() {
  const base = path.resolve(REPO, process.env.MILABOT_BUILD_DIR || 'build');
  const exe = path.join(base, 'sim', 'milabot-sim');
  return fs.existsSync(exe) ? exe : null;
}

// A plan of a short job and the milabot-sim world for it (sim_plan.py).
export function makeSimPlan(dir, box = '4x4x4') {
  const r = spawnSync(PYTHON, [path.join(here, 'sim_plan.py'), dir, box], { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`sim_plan.py failed: ${r.stderr}`);
  return JSON.parse(r.stdout.trim().split('\n').at(-1));
}

// Start milabot-sim on free localhost ports; resolves with its robots ({id, url}) once it prints
// its ready line.
export async function startSim(exe, world, keyFile, extra = []) {
  const args = ['--world', world, '--key-file', keyFile, '--port', '0', ...extra];
  const { child, found } = await startProcess(exe, args, /^(\{"event": ?"ready".*\})$/);
  const ready = JSON.parse(found[0][1]);
  return { child, robots: ready.robots, stop: () => child.kill('SIGTERM') };
}

// GET /world of a running milabot-sim (plain HTTP on a robot's port).
export async function simWorld(url) {
  const r = await fetch(url.replace('ws://', 'http://') + 'world');
  return r.json();
}
