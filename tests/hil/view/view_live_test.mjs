// darwin-view --live following a run as it happens: darwin-view and the page start first (the logs do not
// exist yet), then darwin-sim (ODE, realtime clock, as on the bench) and darwin-walk (realtime, 2 s
// forward) write them. The test watches the ground-truth file itself (inotify) and notes when each row
// lands; the page notes when it drew each row message. The delay, file to screen, is printed (median,
// 95th percentile, max; the README keeps the figures) and only loosely asserted (a shared machine). At the
// end the page holds every row of both files. Then a second run (lockstep) writes the same paths: the page
// starts over, ends with the new rows, and the darwin-walk offset it estimated is the lockstep one.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { watch, openSync, readSync, fstatSync, statSync, closeSync, rmSync, mkdirSync, existsSync, copyFileSync } from 'node:fs';
import path from 'node:path';
import { options, startView, browser, openPage, recordWalk, readCsv, servoMap, recorded, commandShift, sleep, quantile, spread } from './harness.mjs';

const o = options();
const dir = path.join(o.out, 'live');
rmSync(dir, { recursive: true, force: true });
mkdirSync(dir, { recursive: true });
const truthPath = path.join(dir, 'truth.csv'), walkPath = path.join(dir, 'walk.csv');
let view, chrome, page;

before(async () => {
  view = await startView(o, ['--live', truthPath, walkPath]);
  chrome = await browser(o);
  page = await openPage(chrome, view.url);
});
after(async () => {
  await chrome?.close();
  await view?.stop();
});

// When each row's t appeared in the file (ms, wall clock), by inotify on the folder.
function watchRows(file) {
  const landed = new Map();
  let fd = -1, offset = 0, rest = '', header = true;
  const read = () => {
    const now = Date.now();
    if (fd < 0) {
      if (!existsSync(file)) return;
      fd = openSync(file, 'r');
    }
    const size = fstatSync(fd).size;
    if (size < offset || (existsSync(file) && statSync(file).ino !== fstatSync(fd).ino)) {  // a new run: start over
      closeSync(fd);
      fd = openSync(file, 'r');
      offset = 0; rest = ''; header = true;
      landed.clear();
      return read();
    }
    if (size <= offset) return;
    const buf = Buffer.alloc(size - offset);
    readSync(fd, buf, 0, buf.length, offset);
    offset = size;
    const lines = (rest + buf.toString('utf8')).split('\n');
    rest = lines.pop();
    for (const line of lines) {
      if (header) { header = false; continue; }
      const t = Number(line.slice(0, line.indexOf(',')));
      if (!landed.has(t)) landed.set(t, now);
    }
  };
  const w = watch(path.dirname(file), () => read());
  const timer = setInterval(read, 5);  // in case events are coalesced
  return { landed, stop: () => { w.close(); clearInterval(timer); read(); if (fd >= 0) closeSync(fd); } };
}


test('before the run: darwin-view waits for the files, the page says so', async () => {
  assert.match(view.err, /following .*live\/truth\.csv \(ground-truth log\): waiting for it to appear/);
  assert.match(view.err, /following .*live\/walk\.csv \(darwin-walk log\): waiting for it to appear/);
  const status = await page.evaluate(() => document.getElementById('status').textContent);
  assert.match(status, /^live · .*truth\.csv: waiting for it/);
  assert.deepEqual(page.errors, []);
});

// Realtime runs, one after the other on the same files (DARWIN_VIEW_LIVE_RUNS, default 2): each one's delay
// printed, then the median and spread over the runs (a shared machine: one run says little).
const liveRuns = Number(process.env.DARWIN_VIEW_LIVE_RUNS ?? 2);
const perRun = [];
for (let k = 0; k < liveRuns; ++k) test(`realtime run ${k + 1} of ${liveRuns}: the page follows the simulator (delay file -> screen printed)`, async () => {
  const before = await page.evaluate(() => window.darwinView.liveStats().length);
  const watcher = watchRows(truthPath);
  const run = await recordWalk(o, dir, { clock: 'realtime', walk: '0.1,0,0@2', anyExit: true });
  await sleep(500);
  watcher.stop();
  const truth = readCsv(run.truth), walk = readCsv(run.walk);
  copyFileSync(run.truth, path.join(o.out, 'live-realtime-truth.csv'));  // kept (the next test writes over them)
  copyFileSync(run.walk, path.join(o.out, 'live-realtime-walk.csv'));
  const r = await page.evaluate((from) => {
    const v = window.darwinView;
    return { stats: v.liveStats().slice(from), renderMs: v.state.renderMs, renderer: v.renderer(), rows: v.state.truth.rows, walkRows: v.state.walk.rows, time: v.time,
      tTruth: Array.from(v.state.walk.col('t_truth')), offset: v.state.walkOffset, source: v.state.walkOffsetSource, messages: v.messages() };
  }, before);
  assert.deepEqual(r.messages, []);
  assert.equal(r.rows, truth.rows, 'every ground-truth row reached the page');
  assert.equal(r.walkRows, walk.rows, 'every darwin-walk row reached the page');
  assert.equal(r.time, truth.cols.t.at(-1), 'the page shows the newest row');

  // Per row message: when its newest row landed in the file (this test, inotify), was read by darwin-view,
  // reached the page, the frame showing it was sent to the GPU (render() returned) and was drawn (the
  // fence after that frame signalled: what is on the screen, less the browser's compositing).
  const delays = [], sent = [], parts = { server: [], socket: [], frame: [], gpu: [] };
  for (const s of r.stats) {
    const landed = watcher.landed.get(s.t);
    if (landed === undefined || s.shown === null) continue;
    const drawn = s.drawn ?? s.shown;
    delays.push(drawn - landed);
    sent.push(s.shown - landed);
    parts.server.push(s.read - landed);
    parts.socket.push(s.received - s.read);
    parts.frame.push(s.shown - s.received);
    parts.gpu.push(drawn - s.shown);
  }
  const fmt = (xs) => `median ${quantile(xs, 0.5).toFixed(0)}, p95 ${quantile(xs, 0.95).toFixed(0)}, max ${Math.max(...xs).toFixed(0)} ms`;
  console.log(`live delay, row in the file -> drawn on the page, over ${delays.length} row messages (${truth.rows} rows, ` +
    `${(truth.cols.t.at(-1) - truth.cols.t[0]).toFixed(1)} s): ${fmt(delays)} (to the frame sent: ${fmt(sent)}); of it: ` +
    `file -> darwin-view read ${fmt(parts.server)}, read -> page received ${fmt(parts.socket)}, received -> frame sent ${fmt(parts.frame)}, ` +
    `sent -> drawn ${fmt(parts.gpu)}`);
  console.log(`one render() call of the 3D view: ${fmt(r.renderMs)} (commands only; drawn by software WebGL here: ${r.renderer})`);
  perRun.push({ p50: quantile(delays, 0.5), p95: quantile(delays, 0.95), sent50: quantile(sent, 0.5), sent95: quantile(sent, 0.95),
    frame50: quantile(parts.gpu, 0.5) });
  if (perRun.length === liveRuns && liveRuns > 1) {
    const f = (key) => spread(perRun.map((x) => x[key]));
    console.log(`live delay over ${liveRuns} realtime runs, median [min–max] of the runs' figures: drawn median ${f('p50')}, p95 ${f('p95')} ms; ` +
      `frame sent median ${f('sent50')}, p95 ${f('sent95')} ms; sent -> drawn median ${f('frame50')} ms`);
  }
  assert.ok(delays.length > 50, `only ${delays.length} row messages could be timed`);
  assert.ok(quantile(delays, 0.5) < 1000, `median delay ${quantile(delays, 0.5)} ms`);

  // Each darwin-walk row got its ground-truth time as it arrived (t_truth), from the joint angles once 50
  // rows were in. Printed beside the test's own estimate from the angles (the shift that lays the commanded
  // angles over the actual ones, less the servos' lag: that shift less 0.01 s on the fixture's lockstep
  // walk), per quarter of the run; not asserted: in realtime on a loaded machine darwin-walk overruns and
  // darwin-sim's clock stalls, and the servos then follow their commands too loosely for either estimate to
  // be sure (the lockstep run below asserts it exactly).
  const servos = servoMap(o.assets), rec = recorded(o);
  const lag = commandShift(readCsv(rec.truth), readCsv(rec.walk), servos) - 0.01;
  const report = [];
  for (let q = 0; q < 4; ++q) {
    const rows = [Math.floor((walk.rows * q) / 4), Math.floor((walk.rows * (q + 1)) / 4)];
    const expected = commandShift(truth, walk, servos, { rows });
    const given = quantile(r.tTruth.slice(rows[0], rows[1]).map((t, k) => t - walk.cols.t_run[rows[0] + k]), 0.5);
    report.push(`${given.toFixed(3)} (test: ${expected === undefined ? '-' : (expected - lag).toFixed(3)})`);
  }
  console.log(`darwin-walk t_truth - t_run given live (${r.source}), per quarter of the run: ${report.join(', ')} s`);
});

test('a new run on the same files: the page starts over; the lockstep offset is estimated exactly', async () => {
  const run = await recordWalk(o, dir, { clock: 'lockstep', walk: '0.1,0,0@1' });
  await sleep(500);
  const truth = readCsv(run.truth), walk = readCsv(run.walk);
  const r = await page.evaluate(() => {
    const v = window.darwinView;
    return { rows: v.state.truth.rows, walkRows: v.state.walk.rows, t0: v.state.truth.get('t', 0), offset: v.state.walkOffset,
      source: v.state.walkOffsetSource, zmp: v.chartData().x.zmp, tTruth: Array.from(v.state.walk.col('t_truth')), messages: v.messages() };
  });
  assert.deepEqual(r.messages, []);
  assert.equal(r.rows, truth.rows);
  assert.equal(r.walkRows, walk.rows);
  assert.equal(r.t0, truth.cols.t[0]);
  assert.equal(r.source, 'joint angles');
  assert.ok(Math.abs(r.offset - 0.01) < 1e-9, `lockstep offset estimated as ${r.offset}`);
  const exact = r.tTruth.filter((t, k) => Math.abs(t - walk.cols.t_run[k] - 0.01) < 1e-9).length;
  console.log(`lockstep: ${exact} of ${walk.rows} darwin-walk rows given t_run + 0.010 s as they arrived`);
  assert.ok(exact >= 0.95 * walk.rows, `only ${exact} of ${walk.rows} rows at the lockstep offset`);
  const walkAt = new Map(walk.cols.t_run.map((tr, k) => [Math.round((tr + 0.01) * 1000), k]));
  let paired = 0;
  truth.cols.t.forEach((t, i) => {
    const k = walkAt.get(Math.round(t * 1000));
    if (k === undefined) return;
    if (Math.abs(r.tTruth[k] - t) > 1e-9) return;  // one of the few rows given another time
    ++paired;
    assert.ok(r.zmp[i] === walk.cols.zmp_ref_x[k], `zmp_ref_x at t = ${t}`);
  });
  assert.ok(paired >= 0.95 * walk.rows);
  assert.match(view.err, /live\/truth\.csv: the file was replaced or cut back \(a new run\?\): starting over/);
});
