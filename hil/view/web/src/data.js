// The logs as the page holds them: columns of numbers, appended as darwin-view's binary row messages
// arrive (hil/view/README.md, "The WebSocket"), and what is derived from them (footsteps, the controller
// rows that go with each ground-truth row).

export const ROW_HEADER_BYTES = 24;

export class Log {
  constructor(columns) {
    this.columns = columns;
    this.index = Object.fromEntries(columns.map((c, i) => [c, i]));
    this.events = [];
    this.clear();
  }
  has(name) { return name in this.index; }
  // A column as a Float64Array view of its `rows` values (valid until the next append or clear).
  col(name) {
    const c = this.index[name];
    let v = this.views[c];
    if (!v || v.length !== this.rows || v.buffer !== this.data[c].buffer) v = this.views[c] = this.data[c].subarray(0, this.rows);
    return v;
  }
  get(name, row) { return this.data[this.index[name]][row]; }
  clear() {
    this.capacity = 1024;
    this.data = this.columns.map(() => new Float64Array(this.capacity));
    this.views = this.columns.map(() => null);
    this.rows = 0;
    this.events = [];
  }
  // A binary row message: u32 kind, u32 columns, u32 rows, u32 first row, f64 read time, then f64 rows.
  // Columns are typed arrays grown by doubling: one strided copy per column, nothing allocated per value.
  append(buffer) {
    const head = new Uint32Array(buffer, 0, 4);
    const cols = head[1], rows = head[2], first = head[3];
    if (cols !== this.columns.length) throw new Error(`row message has ${cols} columns, expected ${this.columns.length}`);
    if (first !== this.rows) throw new Error(`rows out of order: got row ${first}, have ${this.rows}`);
    const need = this.rows + rows;
    if (need > this.capacity) {
      let cap = this.capacity;
      while (cap < need) cap *= 2;
      this.data = this.data.map((d) => {
        const g = new Float64Array(cap);
        g.set(d.subarray(0, this.rows));
        return g;
      });
      this.capacity = cap;
    }
    const v = new Float64Array(buffer, ROW_HEADER_BYTES, rows * cols);
    const at = this.rows;
    for (let c = 0; c < cols; ++c) {
      const out = this.data[c];
      for (let r = 0, i = c; r < rows; ++r, i += cols) out[at + r] = v[i];
    }
    this.rows += rows;
    return rows;
  }
}

// The last row with t[row] <= t (the first row before the log starts), by bisection.
export function rowAt(times, t) {
  const n = times.length;
  if (n === 0) return -1;
  if (t <= times[0]) return 0;
  if (t >= times[n - 1]) return n - 1;
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}

// For each ground-truth row, the darwin-walk row whose ground-truth time (t_truth) is nearest to it (within
// half a period), or -1. Both are sorted in time, so one merge pass; into `out` (an Int32Array, grown when
// too short), from truth row `from` on (live: only the rows whose pairing can still change are redone).
export function alignWalk(truthT, walkT, out = null, from = 0) {
  if (!out || out.length < truthT.length) {
    const grown = new Int32Array(Math.max(1024, truthT.length * 2));
    if (out) grown.set(out.subarray(0, from));
    out = grown;
  }
  const n = walkT.length;
  let j = from > 0 && n > 0 ? Math.max(0, Math.min(n - 1, rowAt(walkT, truthT[from] ?? 0) - 1)) : 0;
  for (let i = from; i < truthT.length; ++i) {
    const t = truthT[i];
    while (j + 1 < n && Math.abs(walkT[j + 1] - t) <= Math.abs(walkT[j] - t)) ++j;
    out[i] = n > 0 && Math.abs(walkT[j] - t) < 0.005 + 1e-9 ? j : -1;
  }
  return out;
}

// Footsteps: a run of rows in which a foot stands on the ground, with its pose. Planned steps come from
// darwin-walk's foot_* (a foot is down when its planned height is 0), actual ones from the ground truth's
// sole_* while that foot carries more than 5 N (its pose at the middle of the run).
// darwin-walk's rows are placed in time by t_truth, the ground-truth time darwin-view gave each of them.
export function plannedSteps(walk) {
  const steps = [];
  if (!walk || walk.rows === 0) return steps;
  const tcol = walk.col('t_truth');
  for (const foot of ['l', 'r']) {
    const x = walk.col(`foot_${foot}_x`), y = walk.col(`foot_${foot}_y`), z = walk.col(`foot_${foot}_z`),
      yaw = walk.col(`foot_${foot}_yaw`);
    let cur = null;
    for (let i = 0; i < walk.rows; ++i) {
      const down = Math.abs(z[i]) < 1e-4;
      if (down && cur && Math.hypot(x[i] - cur.x, y[i] - cur.y) < 1e-3 && Math.abs(yaw[i] - cur.yaw) < 1e-3) {
        cur.t1 = tcol[i];
        continue;
      }
      if (cur) steps.push(cur);
      cur = down ? { foot, x: x[i], y: y[i], yaw: yaw[i], t0: tcol[i], t1: tcol[i] } : null;
    }
    if (cur) steps.push(cur);
  }
  return steps.sort((a, b) => a.t0 - b.t0);
}

export function actualSteps(truth, from = 0, steps = []) {
  if (!truth || truth.rows === 0 || !truth.has('sole_lx')) return steps;
  const t = truth.col('t');
  for (const foot of ['l', 'r']) {
    const f = truth.col(foot === 'l' ? 'force_l' : 'force_r');
    const x = truth.col(`sole_${foot}x`), y = truth.col(`sole_${foot}y`), yaw = truth.col(`sole_${foot}yaw`);
    let start = -1;
    for (let i = 0; i <= truth.rows; ++i) {
      const loaded = i < truth.rows && f[i] > 5;
      if (loaded && start < 0) start = i;
      if (!loaded && start >= 0) {
        const m = (start + i - 1) >> 1;
        if (!Number.isNaN(x[m])) {
          steps.push({ foot, x: x[m], y: y[m], yaw: yaw[m], t0: t[start], t1: t[i - 1], open: i === truth.rows });
        }
        start = -1;
      }
    }
  }
  return steps.sort((a, b) => a.t0 - b.t0);
}

// darwin-walk's foot point is the ankle axis over the sole; the sole's centre is 1 mm behind it and 11 mm
// outward (docs/darwin-op-model.md 6.1, the URDF's sole collision box).
export const SOLE = { length: 0.105, width: 0.066, back: 0.001, outward: 0.011 };
export function soleCentreFromAnkle(step) {
  const out = step.foot === 'l' ? SOLE.outward : -SOLE.outward;
  const c = Math.cos(step.yaw), s = Math.sin(step.yaw);
  return { x: step.x + c * -SOLE.back - s * out, y: step.y + s * -SOLE.back + c * out };
}
