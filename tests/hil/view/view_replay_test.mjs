// darwin-view replaying the recorded walk (fixture view_record_walk) in headless Chromium: the robot is
// drawn where it stands at t = 0 (robot-coloured pixels; the screenshot is kept as OUT/replay-t0.png),
// the pose at scrubbed times is the log's (joint angles through the servo map, the trunk pose, and the
// soles where the log has them), the charts hold the log's samples, events are marked, play moves time;
// then a 60 s log is opened and the time it takes printed (not asserted tightly: a shared machine).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { options, startView, browser, openPage, readCsv, servoMap, recorded, colourCount, sleep, spread } from './harness.mjs';

const o = options();
const rec = recorded(o);
const truth = readCsv(rec.truth), walk = readCsv(rec.walk);
const servos = servoMap(o.assets);
let view, chrome, page;

before(async () => {
  view = await startView(o, [rec.truth, rec.walk]);
  chrome = await browser(o);
  page = await openPage(chrome, view.url);
  const m = await page.evaluate(() => window.darwinView.openMarks());
  console.log(`open-time ${truth.cols.t.at(-1).toFixed(1)} s log: navigation to first frame drawn with the data ${m.drawn.toFixed(0)} ms ` +
    `(hello ${m.hello.toFixed(0)}, all rows in ${m.snapshot.toFixed(0)}; a first browser start, shaders not cached; ` +
    `renderer ${await page.evaluate(() => window.darwinView.renderer())})`);
});
after(async () => {
  await chrome?.close();
  await view?.stop();
});

test('darwin-view prints what it read, and nothing is wrong', async () => {
  assert.match(view.err, new RegExp(`truth.csv: ${truth.rows} rows, t `));
  assert.match(view.err, new RegExp(`walk.csv: ${walk.rows} rows, t_run `));
  // lockstep: t_run + one period, found from the commanded and actual joint angles
  assert.match(view.err, /darwin-walk t_run \+ 0\.010 s = ground-truth t \(from the commanded and the actual joint angles\)/);
  assert.doesNotMatch(view.err, /error/);
  assert.deepEqual(await page.evaluate(() => window.darwinView.messages()), []);
  assert.deepEqual(page.errors, []);
});

test('the robot is drawn at t = 0 (robot-coloured pixels in the middle of the 3D view)', async () => {
  await page.evaluate(() => window.darwinView.setTime(0));
  await sleep(100);
  const png = await page.screenshot({ path: path.join(o.out, 'replay-t0.png') });
  const rect = await page.evaluate(() => {
    const r = document.getElementById('scene').getBoundingClientRect();
    return { x: r.x, y: r.y, w: r.width, h: r.height };
  });
  const robotColour = await page.evaluate(() => window.darwinView.colors.robot);
  const rgb = [1, 3, 5].map((i) => parseInt(robotColour.slice(i, i + 2), 16));
  // The default camera looks at the trunk from the front right: the robot stands in the middle of the view.
  const box = { x0: rect.x + rect.w * 0.25, x1: rect.x + rect.w * 0.75, y0: rect.y + rect.h * 0.1, y1: rect.y + rect.h * 0.95 };
  const shown = await colourCount(page, png, rgb, box);
  console.log(`robot pixels at t = 0: ${shown.inside} in the expected region (${(100 * shown.inside / shown.area).toFixed(1)} %), ${shown.outside} outside`);
  assert.ok(shown.inside > 0.03 * shown.area, `too few robot-coloured pixels: ${JSON.stringify(shown)}`);
  assert.ok(shown.outside < 0.1 * shown.inside, `robot-coloured pixels outside the region: ${JSON.stringify(shown)}`);
  // ...and they are the robot's: hidden, they are gone.
  await page.evaluate(() => { window.darwinView.scene.robot.visible = false; window.darwinView.setTime(0); });
  const hidden = await colourCount(page, await page.screenshot(), rgb, box);
  await page.evaluate(() => { window.darwinView.scene.robot.visible = true; window.darwinView.setTime(0); });
  assert.ok(hidden.inside < 0.01 * shown.inside, `robot colour without the robot: ${JSON.stringify(hidden)}`);
});

test('the pose at scrubbed times is the log\'s: joint angles, trunk, soles', async () => {
  assert.equal(servos.length, 20);
  const t = truth.cols.t;
  for (const i of [0, Math.floor(t.length * 0.45), Math.floor(t.length * 0.6), Math.floor(t.length * 0.8), t.length - 1]) {
    const shown = await page.evaluate((ti) => {
      const v = window.darwinView;
      v.setTime(ti);
      const soleL = v.linkPoint('footL', [-0.001, 0.011, -0.0335]);  // the sole box's bottom centre
      const soleR = v.linkPoint('footR', [-0.001, -0.011, -0.0335]);
      return { row: v.row, time: v.time, joints: v.jointAngles(), base: v.basePose(), soleL, soleR };
    }, t[i]);
    assert.equal(shown.row, i, `row at t = ${t[i]}`);
    for (const s of servos) {
      const expected = s.sign * (truth.cols[`q_${s.name}`][i] - s.offset);
      assert.ok(Math.abs(shown.joints[s.joint] - expected) < 1e-9, `t = ${t[i]}: ${s.joint} (${s.name}) ${shown.joints[s.joint]} vs ${expected}`);
    }
    for (const [k, c] of [['x', 'base_x'], ['y', 'base_y'], ['z', 'base_z'], ['roll', 'roll'], ['pitch', 'pitch'], ['yaw', 'yaw']])
      assert.ok(Math.abs(shown.base[k] - truth.cols[c][i]) < 1e-9, `t = ${t[i]}: trunk ${k}`);
    // The URDF drawn with the log's angles puts each sole where darwin-sim's ODE robot had it.
    const dl = Math.hypot(shown.soleL[0] - truth.cols.sole_lx[i], shown.soleL[1] - truth.cols.sole_ly[i], shown.soleL[2] - truth.cols.sole_lz[i]);
    const dr = Math.hypot(shown.soleR[0] - truth.cols.sole_rx[i], shown.soleR[1] - truth.cols.sole_ry[i], shown.soleR[2] - truth.cols.sole_rz[i]);
    assert.ok(dl < 0.002 && dr < 0.002, `t = ${t[i]}: soles drawn ${(dl * 1000).toFixed(2)} / ${(dr * 1000).toFixed(2)} mm from the log's`);
  }
});

test('the charts hold the log\'s samples: ZMP reference, CoP, COM in x and y', async () => {
  const data = await page.evaluate(() => window.darwinView.chartData());
  const t = truth.cols.t;
  const n = (v) => (Number.isFinite(v) ? v : null);
  const same = (a, b, what) => assert.ok(a === b, `${what}: ${a} vs ${b}`);  // -0 comes back as 0
  // darwin-walk's row k answers the ground-truth row at t_run + 0.01 s (lockstep pairing).
  const walkAt = new Map(walk.cols.t_run.map((tr, k) => [Math.round((tr + 0.01) * 1000), k]));
  let paired = 0;
  for (const axis of ['x', 'y']) {
    const d = data[axis];
    assert.equal(d.t.length, truth.rows);
    for (let i = 0; i < t.length; ++i) {
      same(d.t[i], t[i], `t row ${i}`);
      same(d.cop[i], n(truth.cols[`cop_${axis}`][i]), `cop_${axis} row ${i}`);
      same(d.com[i], n(truth.cols[`com_${axis}`][i]), `com_${axis} row ${i}`);
      const k = walkAt.get(Math.round(t[i] * 1000));
      same(d.zmp[i], k === undefined ? null : n(walk.cols[`zmp_ref_${axis}`][k]), `zmp_ref_${axis} at t = ${t[i]}`);
      if (k !== undefined) ++paired;
    }
  }
  assert.ok(paired >= 2 * (walk.rows - 1), `only ${paired / 2} of ${walk.rows} darwin-walk rows paired`);
});

test('events are marked on the timeline; footsteps drawn; play moves time', async () => {
  const events = truth.cols.event.filter((e) => e).flatMap((e) => e.split(';'));
  const marks = await page.evaluate(() => [...document.querySelectorAll('#marks .mark')].map((m) => m.title));
  assert.equal(marks.length, events.length, `marks ${JSON.stringify(marks)} vs events ${JSON.stringify(events)}`);
  const steps = await page.evaluate(() => ({ plan: window.darwinView.plannedSteps(), actual: window.darwinView.actualSteps() }));
  assert.ok(steps.plan.length >= 6, `planned steps: ${steps.plan.length}`);
  assert.ok(steps.actual.length >= 6, `actual steps: ${steps.actual.length}`);
  // The walk ends ~0.3 m ahead: the last planned steps are there, on both feet.
  const far = steps.plan.filter((s) => s.x > 0.25);
  assert.deepEqual([...new Set(far.map((s) => s.foot))].sort(), ['l', 'r']);
  await page.evaluate(() => { window.darwinView.setTime(1); window.darwinView.play(4); });
  await sleep(600);
  const t = await page.evaluate(() => { window.darwinView.pause(); return window.darwinView.time; });
  assert.ok(t > 1.5, `time after 0.6 s of play at 4x: ${t}`);
});

test('a 60 s log opens (time printed; the README keeps the figures)', async () => {
  // 60 s of walking: the recorded rows repeated, time shifted (and moved ahead so steps do not overlap).
  const span = truth.cols.t.at(-1);
  const copies = Math.ceil(60 / span);
  const tl = readFileSync(rec.truth, 'utf8').split('\n').filter((l) => l);
  const wl = readFileSync(rec.walk, 'utf8').split('\n').filter((l) => l);
  const forward = new Set(['base_x', 'com_x', 'cop_x', 'sole_lx', 'sole_rx', 'zmp_ref_x', 'com_ref_x', 'zmp_meas_x',
    'foot_l_x', 'foot_r_x', 'com_est_x']);
  const shift = (line, names, dt, dx) => line.split(',').map((c, i) => {
    const n = names[i];
    if (n === 't' || n === 't_run') return (Number(c) + dt).toFixed(4);
    if (forward.has(n)) return (Number(c) + dx).toFixed(6);
    return c;
  }).join(',');
  const tn = tl[0].split(','), wn = wl[0].split(',');
  const T = [tl[0]], W = [wl[0]];
  for (let k = 0; k < copies; ++k) {
    const dt = k * span, dx = k * 0.32;
    for (const l of tl.slice(1)) T.push(shift(l, tn, dt, dx));
    for (const l of wl.slice(1)) W.push(shift(l, wn, dt, dx));
  }
  const truth60 = path.join(o.out, 'truth-60s.csv'), walk60 = path.join(o.out, 'walk-60s.csv');
  writeFileSync(truth60, `${T.join('\n')}\n`);
  writeFileSync(walk60, `${W.join('\n')}\n`);
  const v = await startView(o, [truth60, walk60], 'darwin-view 60 s');
  // Opened OPENS times (a new page each, same browser: the first page above started it), so the figures
  // are a median and a spread measured in one run on a shared machine.
  const opens = Number(process.env.DARWIN_VIEW_OPENS ?? 5);
  const runs = [];
  try {
    for (let k = 0; k < opens; ++k) {
      const start = Date.now();
      const p = await openPage(chrome, v.url);
      const wall = Date.now() - start;
      const r = await p.evaluate(() => ({ open: window.darwinView.openMs(), marks: window.darwinView.openMarks(),
        rows: window.darwinView.chartData().x.t.length, bytes: window.darwinView.state.rowBytes,
        resources: performance.getEntriesByType('resource').map((e) => ({ name: e.name.split('/').pop(), end: e.responseEnd })) }));
      assert.equal(r.rows, truth60Rows(v));
      assert.ok(r.open < 30000, `a 60 s log took ${r.open} ms to open`);
      assert.deepEqual(p.errors, []);
      runs.push({ ...r.marks, open: r.open, wall, bytes: r.bytes, appjs: r.resources.find((e) => e.name === 'app.js')?.end });
      if (k === opens - 1) await p.screenshot({ path: path.join(o.out, 'replay-60s.png') });
      await p.close();
    }
  } finally {
    await v.stop();
  }
  const read = v.err.match(/truth-60s.csv: (\d+) rows, t [\d.]+ \.\. ([\d.]+) s \(read in (\d+) ms\)/);
  const wread = v.err.match(/walk-60s.csv: (\d+) rows, t_run [\d.]+ \.\. ([\d.]+) s \(read in (\d+) ms\)/);
  assert.ok(Number(read[2]) >= 59.9);
  const col = (f) => runs.map(f).filter((x) => Number.isFinite(x));
  console.log(`open-time 60 s log (${read[1]} + ${wread[1]} rows; darwin-view read them in ${read[3]} + ${wread[3]} ms before serving), ` +
    `median [min–max] of ${opens} opens, ms from navigation: first frame drawn with the data ${spread(col((m) => m.open))}; ` +
    `goto to drawn ${spread(col((m) => m.wall))}`);
  console.log(`  parts: app.js loaded ${spread(col((m) => m.appjs))}, running ${spread(col((m) => m.script))}, WebGL up ${spread(col((m) => m.scene))}, ` +
    `charts ${spread(col((m) => m.charts))}, hello ${spread(col((m) => m.hello))}, first rows ${spread(col((m) => m.rows))}, ` +
    `all rows in ${spread(col((m) => m.snapshot))} (${(runs[0].bytes / 1048576).toFixed(1)} MiB of rows), robot ${spread(col((m) => m.robot))}, ` +
    `warm-up frame sent ${spread(col((m) => m.warm))}, ready ${spread(col((m) => m.ready))}, ` +
    `render() returned ${spread(col((m) => m.firstFrame))}, drawn ${spread(col((m) => m.drawn))}`);
  console.log(`  steps of the first frame: charts built ${spread(col((m) => m.chartsMs), 1)} ms, footsteps ${spread(col((m) => m.stepsMs), 1)} ms, ` +
    `render() ${spread(col((m) => m.firstFrame - m.ready), 1)} ms, render() to drawn ${spread(col((m) => m.drawn - m.firstFrame), 1)} ms`);
});

function truth60Rows(v) {
  return Number(v.err.match(/truth-60s.csv: (\d+) rows/)[1]);
}
