// Shared by darwin-view's browser tests: the command line CMake passes (paths of the programs, the npm
// packages, the output folder), starting darwin-view / darwin-sim / darwin-walk as processes, headless
// Chromium through puppeteer-core, the logs read back independently of darwin-view (CSV, servo map).
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import { mkdirSync, readFileSync, existsSync, rmSync } from 'node:fs';
import path from 'node:path';

export function options() {
  const o = {};
  const argv = process.argv.slice(2);
  for (let i = 0; i < argv.length; ++i) if (argv[i].startsWith('--')) o[argv[i].slice(2)] = argv[++i];
  for (const k of ['view', 'sim', 'walk', 'chromium', 'modules', 'assets', 'out'])
    if (!o[k]) throw new Error(`harness: --${k} missing (the tests are run by ctest with CMake's arguments)`);
    else o[k] = path.resolve(o[k]);
  mkdirSync(o.out, { recursive: true });
  return o;
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Every process a test started (its programs, Chromium) is killed when the test's process ends, however
// it ends; a test still running after 290 s (ctest gives 300) fails with that line instead of hanging.
const children = new Set();
process.on('exit', () => { for (const c of children) try { c.kill('SIGKILL'); } catch { /* gone */ } });
setTimeout(() => {
  console.error('harness: still running after 290 s: giving up');
  process.exit(1);
}, 290000).unref();

// A child process whose stderr is collected; `line(re)` waits for a line matching re.
export function start(cmd, args, { cwd, name } = {}) {
  const child = spawn(cmd, args, { cwd, stdio: ['ignore', 'pipe', 'pipe'] });
  children.add(child);
  const p = { child, name: name ?? path.basename(cmd), out: '', err: '', exited: null };
  child.stdout.on('data', (d) => { p.out += d; });
  child.stderr.on('data', (d) => { p.err += d; });
  p.exit = new Promise((resolve) => {
    child.on('exit', (code, signal) => { children.delete(child); p.exited = { code, signal }; resolve(p.exited); });
    child.on('error', (e) => { p.err += `${e.message}\n`; p.exited = { code: null, error: e.message }; resolve(p.exited); });
  });
  p.line = async (re, timeoutMs = 15000) => {
    const until = Date.now() + timeoutMs;
    for (;;) {
      const m = p.err.match(re);
      if (m) return m;
      if (p.exited) throw new Error(`${p.name} exited (${JSON.stringify(p.exited)}) before printing ${re}:\n${p.err}`);
      if (Date.now() > until) throw new Error(`${p.name}: no line ${re} within ${timeoutMs} ms:\n${p.err}`);
      await sleep(20);
    }
  };
  p.stop = async (signal = 'SIGTERM', timeoutMs = 5000) => {
    if (!p.exited) child.kill(signal);
    const t = setTimeout(() => { if (!p.exited) child.kill('SIGKILL'); }, timeoutMs);
    const r = await p.exit;
    clearTimeout(t);
    return r;
  };
  return p;
}

// darwin-view on a free port; resolves once it serves, with its URL.
export async function startView(o, args, name = 'darwin-view') {
  const v = start(o.view, ['--port', '0', '--assets', o.assets, ...args], { cwd: o.out, name });
  const m = await v.line(/serving (http:\/\/[\d.]+:\d+\/)/);
  v.url = m[1];
  v.port = Number(new URL(v.url).port);
  return v;
}

// Chromium's command line. Root in a container: no sandbox. No GPU here, so WebGL is drawn by SwiftShader
// (on the CPU), which Chromium allows only with --enable-unsafe-swiftshader. DARWIN_VIEW_CHROMIUM picks how
// the rest of the page is drawn:
//   software (default): as Chromium does by itself on a machine without a GPU: the page composited and
//     its canvases (the charts) drawn by the CPU (Skia), only WebGL by SwiftShader;
//   swiftshader-gpu: --use-angle=swiftshader makes SwiftShader Chromium's "GPU" for everything, the page's
//     compositing and 2D canvases too (what these tests used before; slower on 2 cores: README).
export function chromiumFlags(mode = process.env.DARWIN_VIEW_CHROMIUM ?? 'software') {
  const common = ['--no-sandbox', '--enable-unsafe-swiftshader', '--disable-dev-shm-usage', '--window-size=1280,800'];
  if (mode === 'swiftshader-gpu') return [...common, '--use-angle=swiftshader', '--disable-gpu-sandbox'];
  if (mode === 'software') return common;
  throw new Error(`DARWIN_VIEW_CHROMIUM=${mode}: software or swiftshader-gpu`);
}

export async function browser(o) {
  const require = createRequire(path.join(o.modules, '..', 'package.json'));
  const puppeteer = require('puppeteer-core');
  const b = await puppeteer.launch({
    executablePath: o.chromium,
    headless: true,
    args: chromiumFlags(),
    protocolTimeout: 60000,
  });
  const proc = b.process();
  if (proc) {
    children.add(proc);
    proc.on('exit', () => children.delete(proc));
  }
  const close = b.close.bind(b);
  b.close = async () => {  // a browser that does not close within 5 s is killed
    await Promise.race([close(), sleep(5000)]);
    if (proc && proc.exitCode === null && proc.signalCode === null) proc.kill('SIGKILL');
  };
  return b;
}

export async function openPage(b, url, { width = 1280, height = 800 } = {}) {
  const page = await b.newPage();
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') page.errors.push(`console: ${m.text()}`); });
  await page.setViewport({ width, height });
  await page.goto(url);
  await page.waitForFunction(() => window.darwinView && window.darwinView.ready && window.darwinView.openMs() !== null,
    { timeout: 30000, polling: 50 });
  return page;
}

// Median and spread of a list of numbers, for the printed measurements.
export const quantile = (xs, q) => {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))];
};
export const spread = (xs, digits = 0) =>
  xs.length ? `${quantile(xs, 0.5).toFixed(digits)} [${Math.min(...xs).toFixed(digits)}–${Math.max(...xs).toFixed(digits)}]` : '-';

// darwin-sim (ODE, lockstep or realtime) on a pty in `dir` and darwin-walk driving it; both logs in dir.
// anyExit: whatever darwin-walk's exit (a fall, a lost bus: realtime on a loaded machine), the logs it
// wrote are a run like any other.
export async function recordWalk(o, dir, { walk = '0.1,0,0@3', clock = 'lockstep', truth = 'truth.csv', log = 'walk.csv',
  onStarted, anyExit = false } = {}) {
  mkdirSync(dir, { recursive: true });
  const pty = path.join(dir, 'pty');
  rmSync(pty, { force: true });
  const sim = start(o.sim, ['--pty', pty, '--plant', 'ode', '--clock', clock, '--log', truth], { cwd: dir, name: 'darwin-sim' });
  await sim.line(/serving on/);
  if (onStarted) await onStarted();
  const w = start(o.walk, ['--port', pty, '--clock', clock, '--walk', walk, '--log', log, '--timeout-margin-ms', '200'],
    { cwd: dir, name: 'darwin-walk' });
  const r = await w.exit;
  await sim.stop('SIGTERM');
  if (r.code !== 0 && !anyExit) throw new Error(`darwin-walk exit ${JSON.stringify(r)}:\n${w.out}\n${w.err}\n${sim.err}`);
  return { truth: path.join(dir, truth), walk: path.join(dir, log), sim, walkProcess: w };
}

// A CSV log as columns of numbers (and the raw cells of `event`).
export function readCsv(file) {
  const lines = readFileSync(file, 'utf8').split('\n').filter((l) => l.length);
  const names = lines[0].split(',');
  const cols = Object.fromEntries(names.map((n) => [n, []]));
  for (const line of lines.slice(1)) {
    const cells = line.split(',');
    names.forEach((n, i) => cols[n].push(n === 'event' ? cells[i] : Number(cells[i])));
  }
  return { names, cols, rows: lines.length - 1 };
}

// assets/darwin-op-servos.yaml's servo lines, read with a pattern (one flow mapping per line).
export function servoMap(assets) {
  const text = readFileSync(path.join(assets, 'darwin-op-servos.yaml'), 'utf8');
  const re = /\{id:\s*(\d+),\s*name:\s*(\w+),\s*joint:\s*(\w+),\s*sign:\s*(-?[\d.]+),\s*offset_rad:\s*(-?[\d.]+)\}/g;
  return [...text.matchAll(re)].map((m) => ({ id: Number(m[1]), name: m[2], joint: m[3], sign: Number(m[4]), offset: Number(m[5]) }));
}

// The walk the fixture recorded (tests/hil/view/record_walk.mjs).
export function recorded(o) {
  const dir = path.join(o.out, 'walk');
  const truth = path.join(dir, 'truth.csv'), walk = path.join(dir, 'walk.csv');
  if (!existsSync(truth) || !existsSync(walk)) throw new Error(`${dir}: no recorded walk (ctest fixture view_record_walk)`);
  return { dir, truth, walk };
}

// Screenshot pixels: counts of pixels near `rgb` (by hue, saturation and value) in a box.
export async function colourCount(page, png, rgb, box) {
  return page.evaluate(async (b64, rgb, box) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const hsv = (r, g, b) => {
      const max = Math.max(r, g, b), min = Math.min(r, g, b), d = max - min;
      let h = 0;
      if (d > 0) h = max === r ? ((g - b) / d) % 6 : max === g ? (b - r) / d + 2 : (r - g) / d + 4;
      return [(h * 60 + 360) % 360, max ? d / max : 0, max / 255];
    };
    const [H] = hsv(...rgb);
    const data = ctx.getImageData(0, 0, c.width, c.height).data;
    let inside = 0, outside = 0;
    for (let y = 0; y < c.height; ++y) for (let x = 0; x < c.width; ++x) {
      const i = (y * c.width + x) * 4;
      const [h, s, v] = hsv(data[i], data[i + 1], data[i + 2]);
      const dh = Math.min(Math.abs(h - H), 360 - Math.abs(h - H));
      if (dh < 12 && s > 0.55 && v > 0.25) {
        if (x >= box.x0 && x < box.x1 && y >= box.y0 && y < box.y1) ++inside; else ++outside;
      }
    }
    return { inside, outside, area: (box.x1 - box.x0) * (box.y1 - box.y0) };
  }, png.toString('base64'), rgb, box);
}

// The shift s (s, on the 10 ms grid) that best lays darwin-walk's commanded servo angles (q_cmd_ID at
// t_run) over darwin-sim's actual ones (q_NAME at t_run + s): the time offset between the two logs plus
// the servos' lag. An estimate of the offset made from the angles alone, to check darwin-view's.
export function commandShift(truth, walk, servos, { range = [-3, 10], rows = [0, walk.rows] } = {}) {
  const at = new Map(truth.cols.t.map((t, i) => [Math.round(t * 100), i]));  // realtime rows are near the grid
  let best = null;
  for (let s = Math.round(range[0] * 100); s <= Math.round(range[1] * 100); ++s) {
    let sum = 0, n = 0;
    for (let k = rows[0]; k < rows[1]; ++k) {
      const i = at.get(Math.round(walk.cols.t_run[k] * 100) + s);
      if (i === undefined) continue;
      for (const sv of servos) {
        const d = truth.cols[`q_${sv.name}`][i] - walk.cols[`q_cmd_${sv.id}`][k];
        sum += d * d;
        ++n;
      }
    }
    if (n >= servos.length * (rows[1] - rows[0]) * 0.8 && (!best || sum / n < best.rms2)) best = { shift: s / 100, rms2: sum / n };
  }
  return best?.shift;
}
