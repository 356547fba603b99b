// darwin-view's page: connects to the server's WebSocket, holds the logs, and ties the 3D view, the charts
// and the timeline to one time. Everything a test needs is on window.darwinView (hil/view/README.md).
import 'uplot/dist/uPlot.min.css';
import './style.css';
import { Log, rowAt, alignWalk, plannedSteps, actualSteps } from './data.js';
import { Scene, COLORS } from './scene.js';
import { Charts } from './charts.js';

const $ = (id) => document.getElementById(id);

const state = {
  mode: null,            // 'replay' | 'live'
  hello: null,
  truth: null,
  walk: null,
  walkOffset: 0.01,
  walkOffsetSource: 'default',
  walkRows: null,        // per ground-truth row: the darwin-walk row that goes with it, or -1 (Int32Array)
  walkRowsN: 0,          // ground-truth rows paired so far
  alignFrom: 0,          // the first ground-truth row whose pairing may change as darwin-walk rows arrive
  zmpFrom: 0,            // the first chart row whose ZMP reference must be redone
  full: true,            // charts and pairing to be rebuilt whole (first snapshot, reset, rows retimed)
  chartRows: 0,          // ground-truth rows in the charts' arrays
  time: 0,
  playing: false,
  speed: 1,
  followLive: true,
  ready: false,          // the first snapshot is in and drawn
  robotLoaded: false,
  messages: [],
  status: {},
  dirty: { charts: true, steps: true, pose: true, align: true },
  lastChartUpdate: 0,
  liveStats: [],         // per live row message: t of its last row, server read time, received, shown (ms)
  pendingShown: [],
  openedAt: performance.now(),
  renderMs: [],          // the last 200 renders of the 3D view, ms
  readyAt: null,
  marks: {},             // performance.now() of: hello, snapshot, robot, ready (the open time's parts)
};

// Connect first: the handshake and the rows come in while WebGL starts (messages are handled after this
// module has run, when scene and charts exist).
connect();
const scene = new Scene($('scene'));
state.marks.scene = performance.now();
// The shaders compiled now and drawn with once when the robot is in, while the rows arrive (Scene.prepare).
scene.prepare();

const charts = new Charts([$('chart-x'), $('chart-y')], (t) => {
  state.playing = false;
  setTime(t);
});
state.marks.charts = performance.now();

// ---- messages and status ----------------------------------------------------------------------------

function showMessage(level, text) {
  if (state.messages.some((m) => m.text === text)) return;
  state.messages.push({ level, text });
  const div = document.createElement('div');
  div.className = level;
  div.textContent = text;
  $('messages').appendChild(div);
}

function statusLine() {
  const parts = [state.mode ?? 'connecting…'];
  for (const key of ['truth', 'walk']) {
    const info = state.hello?.[key];
    if (!info) continue;
    const log = state[key];
    const s = state.status[key] ?? '';
    const times = key === 'walk' ? walkRunTimes() : log?.col('t');
    const span = log && log.rows ? `${log.rows} rows, ${times[0].toFixed(2)}–${times[log.rows - 1].toFixed(2)} s` : 'no rows';
    parts.push(`${info.path}: ${s === 'waiting' ? 'waiting for it' : span}${s === 'damaged' ? ' (damaged)' : ''}`);
  }
  if (state.walk?.rows) parts.push(`darwin-walk t_run + ${state.walkOffset.toFixed(3)} s = t (${state.walkOffsetSource})`);
  $('status').textContent = parts.join(' · ');
}

// ---- the connection ---------------------------------------------------------------------------------

// The WebSocket lives in a worker: a large row message is put together there, on another thread, while this
// one starts WebGL; each message is then handed over whole (an ArrayBuffer moved, not copied).
let socket, socketCode;  // no initialiser: connect() runs above this line
function connect() {
  const url = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`;
  socket?.terminate();
  const code = `
    onmessage = (e) => {
      const ws = new WebSocket(e.data);
      ws.binaryType = 'arraybuffer';
      ws.onmessage = (m) => (typeof m.data === 'string' ? postMessage(m.data) : postMessage(m.data, [m.data]));
      ws.onclose = () => postMessage(null);
    };`;
  socketCode ??= URL.createObjectURL(new Blob([code], { type: 'text/javascript' }));
  socket = new Worker(socketCode);
  socket.onmessage = (e) => {
    if (e.data === null) {
      if (state.hello) showMessage('warning', 'darwin-view: the connection to darwin-view closed (stopped?); retrying every second');
      setTimeout(connect, 1000);
    } else if (typeof e.data === 'string') {
      onText(JSON.parse(e.data));
    } else {
      onRows(e.data);
    }
  };
  socket.postMessage(url);
}

function onText(m) {
  switch (m.type) {
    case 'hello': {
      const again = state.hello !== null;
      state.hello = m;
      state.marks.hello = performance.now();
      state.mode = m.mode;
      state.truth = new Log(m.truth.columns);
      state.walk = m.walk ? new Log(m.walk.columns) : null;
      state.walkOffset = m.walk_offset;
      state.walkOffsetSource = m.walk_offset_source;
      state.ready = false;
      if (again) {  // reconnected: the server sends everything again
        state.messages = [];
        $('messages').textContent = '';
      }
      $('follow-live-label').hidden = m.mode !== 'live';
      state.walkRowsN = state.alignFrom = state.zmpFrom = 0;  // everything comes again: rebuilt whole
      state.full = true;
      if (!state.robotLoaded && !state.robotLoading) {
        state.robotLoading = true;
        scene.loadRobot(m.urdf, m.servos).then(() => {
          state.marks.robot = performance.now();
          scene.warmUp();
          state.marks.warm = performance.now();
          state.robotLoaded = true;
          state.dirty.pose = true;
        }).catch((err) => showMessage('error', `darwin-view: error: cannot draw the robot: ${err.message}`));
      }
      markDirty();
      break;
    }
    case 'events': {
      const log = state[m.log];
      if (log) log.events.push(...m.events);
      updateMarks();
      break;
    }
    case 'status':
      state.status[m.log] = m.state;
      break;
    case 'reset': {
      const log = state[m.log];
      if (log) log.clear();
      if (m.log === 'truth') state.time = 0;
      updateMarks();
      markDirty(true);
      break;
    }
    case 'walk_time': {  // darwin-view timed darwin-walk's rows anew (live): from row `from` on, t_run + offset
      const w = state.walk;
      if (!w) break;
      const tt = w.col('t_truth'), tr = w.col('t_run');
      for (let j = m.from; j < w.rows; ++j) tt[j] = tr[j] + m.offset;
      markDirty(true);
      break;
    }
    case 'offset':  // rows already here keep the time they were given (unless walk_time); the status line
      state.walkOffset = m.walk_offset;
      state.walkOffsetSource = m.source;
      break;
    case 'message':
      showMessage(m.level, m.text);
      break;
    case 'ready':
      state.snapshotIn = true;
      state.marks.snapshot = performance.now();
      break;
  }
  state.dirty.status = true;
}

function onRows(buffer) {
  const kind = new Uint32Array(buffer, 0, 1)[0];
  const log = kind === 1 ? state.truth : state.walk;
  if (!log) return;
  const received = Date.now();
  state.marks.rows ??= performance.now();
  state.rowBytes = (state.rowBytes ?? 0) + buffer.byteLength;
  const rows = log.append(buffer);
  if (kind === 1 && state.mode === 'live' && state.snapshotIn) {
    const read = new Float64Array(buffer, 16, 1)[0];
    state.pendingShown.push({ t: log.get('t', log.rows - 1), rows, read, received, shown: null, drawn: null });
  }
  if (rows) markDirty();
  state.dirty.status = true;  // written at the next frame, not per message
}

function markDirty(full = false) {
  state.dirty.charts = state.dirty.steps = state.dirty.pose = state.dirty.align = true;
  if (full) state.full = true;
}

// ---- time ---------------------------------------------------------------------------------------------

function span() {
  const t = state.truth?.col('t');
  return t && t.length ? [t[0], t[t.length - 1]] : [0, 0];
}

function setTime(t) {
  const [t0, t1] = span();
  state.time = Math.min(Math.max(t, t0), t1);
  if (state.mode === 'live' && state.time < t1 - 1e-9) {
    state.followLive = false;
    $('follow-live').checked = false;
  }
  state.dirty.pose = true;
}

function updateTimeline() {
  const [t0, t1] = span();
  const scrub = $('scrub');
  scrub.min = t0;
  scrub.max = t1;
  scrub.step = 0.01;
  if (document.activeElement !== scrub || !state.scrubbing) scrub.value = state.time;
  $('time').textContent = `${state.time.toFixed(2)} / ${t1.toFixed(2)} s`;
  $('play').textContent = state.playing ? '❚❚' : '▶';
}

function updateMarks() {
  const marks = $('marks');
  marks.textContent = '';
  const [t0, t1] = span();
  const events = state.truth ? state.truth.events : [];
  charts.setEvents(events);
  if (!(t1 > t0)) return;
  for (const [t, kind] of events) {
    const d = document.createElement('div');
    d.className = `mark ${kind}`;
    d.style.left = `${((t - t0) / (t1 - t0)) * 100}%`;
    d.title = `${kind} at ${t.toFixed(2)} s`;
    d.addEventListener('click', () => {
      state.playing = false;
      setTime(t);
    });
    marks.appendChild(d);
  }
}

// ---- derived data --------------------------------------------------------------------------------------

// darwin-walk's rows by their ground-truth time (darwin-view sets t_truth = t_run + the offset, README).
function walkTimes() {
  const w = state.walk;
  return w && w.rows ? w.col('t_truth') : [];
}
function walkRunTimes() {
  const w = state.walk;
  if (!w || !w.rows) return [];
  return Number.isFinite(w.get('t_run', 0)) ? w.col('t_run') : w.col('t');
}

// The charts' arrays: built whole (replay, a reset, darwin-walk rows retimed), else extended by the rows
// that arrived and, for the ZMP reference, redone from the first row whose pairing could have changed.
const nn = (v) => (Number.isFinite(v) ? v : null);
function rebuildCharts(keepZoom) {
  const truth = state.truth;
  if (!truth) return;
  const byAxis = {};
  for (const axis of ['x', 'y']) byAxis[axis] = { zmp: [], cop: [], com: [] };
  charts.setData([], byAxis, keepZoom);
  state.chartRows = 0;
  extendCharts(0);
}

function extendCharts(zmpFrom) {
  const truth = state.truth, n = truth.rows, have = state.chartRows;
  const x = charts.x;
  const t = truth.col('t');
  for (let i = have; i < n; ++i) x.push(t[i]);
  const zref = {};
  for (const axis of ['x', 'y']) {
    const s = charts.byAxis[axis];
    for (const [key, name] of [['cop', `cop_${axis}`], ['com', `com_${axis}`]]) {
      const out = s[key];
      if (!truth.has(name)) {
        for (let i = have; i < n; ++i) out.push(null);
        continue;
      }
      const col = truth.col(name);
      for (let i = have; i < n; ++i) out.push(nn(col[i]));
    }
    zref[axis] = state.walk && state.walk.rows ? state.walk.col(`zmp_ref_${axis}`) : null;
    const zmp = s.zmp, rows = state.walkRows, z = zref[axis];
    zmp.length = n;
    for (let i = Math.min(zmpFrom, have); i < n; ++i) {
      const j = rows && i < state.walkRowsN ? rows[i] : -1;
      zmp[i] = j >= 0 && z ? nn(z[j]) : null;
    }
  }
  state.chartRows = n;
  charts.refresh();
}

function rebuildSteps() {
  scene.setPlannedSteps(plannedSteps(state.walk));
  scene.setActualSteps(actualSteps(state.truth));
}

// ---- the frame loop -------------------------------------------------------------------------------------

let lastFrame = performance.now();
function frame(now) {
  step(now);
  requestAnimationFrame(frame);
}

function step(now) {
  const dt = Math.min(0.1, (now - lastFrame) / 1000);
  lastFrame = now;
  const truth = state.truth;
  if (truth && truth.rows) {
    const [t0, t1] = span();
    if (state.mode === 'live' && state.followLive) {
      if (state.time !== t1) state.dirty.pose = true;
      state.time = t1;
    } else if (state.playing) {
      state.time += dt * state.speed;
      if (state.time >= t1) {
        state.time = t1;
        if (state.mode !== 'live') state.playing = false;
      }
      state.dirty.pose = true;
    }
    const live = state.mode === 'live';
    const full = state.full;
    if (state.dirty.align && state.snapshotIn) {
      const t = truth.col('t'), wt = walkTimes();
      const from = full ? 0 : Math.min(state.alignFrom, state.walkRowsN);
      state.walkRows = alignWalk(t, wt, state.walkRows, from);
      state.walkRowsN = truth.rows;
      state.zmpFrom = Math.min(state.zmpFrom, from);
      // darwin-walk rows come in time order: pairings well before its newest row are final.
      state.alignFrom = !state.walk ? truth.rows : wt.length ? Math.max(0, rowAt(t, wt[wt.length - 1] - 0.02)) : 0;
      state.dirty.align = false;
    }
    if (state.dirty.charts && state.snapshotIn && (!live || now - state.lastChartUpdate > 100 || !state.ready)) {
      const c0 = performance.now();
      if (full) rebuildCharts(live && state.ready);
      else extendCharts(state.zmpFrom);
      state.marks.chartsMs ??= performance.now() - c0;
      state.zmpFrom = Infinity;
      state.full = false;
      state.lastChartUpdate = now;
      state.dirty.charts = false;
      state.dirty.pose = true;
      updateMarks();
    }
    if (state.dirty.steps && state.snapshotIn && (!live || now - (state.lastStepUpdate ?? 0) > 250 || !state.ready)) {
      const s0 = performance.now();
      rebuildSteps();
      state.marks.stepsMs ??= performance.now() - s0;
      state.lastStepUpdate = now;
      state.dirty.steps = false;
      state.dirty.pose = true;
    }
    if (state.dirty.pose) {
      const row = rowAt(truth.col('t'), state.time);
      state.row = row;
      const walkRow = row >= 0 && row < state.walkRowsN ? state.walkRows[row] : -1;
      scene.update(truth, row, state.walk, walkRow);
      $('fallen').hidden = !(truth.has('fallen') && truth.get('fallen', row) === 1);
      charts.setTime(state.time);
      state.dirty.pose = false;
      scene.needsRender = true;
    }
    if (!state.ready && state.snapshotIn && state.robotLoaded) {
      if (state.time < t0) state.time = t0;
      state.ready = true;
      state.readyAt = state.marks.ready = performance.now();
    }
  } else if (state.snapshotIn && !state.ready && (state.status.truth === 'waiting' || state.status.truth === 'damaged' ||
             state.messages.length)) {
    state.ready = true;  // nothing to show (yet): the page is as complete as it gets
    state.readyAt = performance.now();
  }
  updateTimeline();
  if (state.dirty.status) {
    statusLine();
    state.dirty.status = false;
  }
  // Only when something moved, and not before everything is in (the first frame is the complete one): with
  // software WebGL (no GPU) a frame costs tens of ms of CPU, which a simulator on the same machine needs.
  // One frame at a time: the next is rendered once the last one is drawn (its fence), never queued behind it
  // (without a GPU, frames sent faster than the CPU renderer draws them wait in line, each newer row later).
  if (scene.needsRender && state.ready && (!state.frameInFlight || state.forceRender)) {
    state.forceRender = false;
    const r0 = performance.now();
    scene.render();
    const r1 = performance.now();
    state.renderMs.push(r1 - r0);
    if (state.renderMs.length > 200) state.renderMs.shift();
    scene.needsRender = false;
    const first = state.marks.firstFrame === undefined;
    if (first) state.marks.firstFrame = r1;
    // The live rows this frame shows: sent (render() returned) now, drawn when the fence says so.
    const shown = state.pendingShown;
    state.pendingShown = [];
    const sent = Date.now();
    for (const s of shown) s.shown = sent;
    // (at most 200 ms: Chromium with SwiftShader as its GPU reports fences very late, README "Measured")
    const frame = state.frameInFlight = {};
    setTimeout(() => { if (state.frameInFlight === frame) state.frameInFlight = false; }, 200);
    scene.whenDrawn().then((at) => {
      if (state.frameInFlight === frame) state.frameInFlight = false;
      if (first) state.marks.drawn = at;
      const drawn = Date.now() - (performance.now() - at);
      for (const s of shown) s.drawn = drawn;
    });
    if (shown.length) {
      state.liveStats.push(...shown);
      if (state.liveStats.length > 20000) state.liveStats.splice(0, state.liveStats.length - 20000);
    }
  }
}

// ---- controls -------------------------------------------------------------------------------------------

$('play').addEventListener('click', () => {
  const [, t1] = span();
  if (!state.playing && state.time >= t1 && state.mode !== 'live') state.time = span()[0];
  state.playing = !state.playing;
  if (state.mode === 'live' && state.playing) {
    state.followLive = false;
    $('follow-live').checked = false;
  }
});
$('speed').addEventListener('change', (e) => { state.speed = Number(e.target.value); });
$('scrub').addEventListener('input', (e) => {
  state.playing = false;
  state.scrubbing = true;
  setTime(Number(e.target.value));
});
$('scrub').addEventListener('change', () => { state.scrubbing = false; });
$('follow-live').addEventListener('change', (e) => {
  state.followLive = e.target.checked;
  if (state.followLive) state.playing = false;
});
$('follow-robot').addEventListener('change', (e) => { scene.followRobot = e.target.checked; });
$('show-plan').addEventListener('change', (e) => { scene.planGroup.visible = e.target.checked; scene.needsRender = true; });
$('show-steps').addEventListener('change', (e) => { scene.stepGroup.visible = e.target.checked; scene.needsRender = true; });
window.addEventListener('keydown', (e) => {
  if (e.target.tagName === 'INPUT' && e.target.type !== 'range') return;
  if (e.key === ' ') { $('play').click(); e.preventDefault(); }
  if (e.key === 'ArrowRight') setTime(state.time + (e.shiftKey ? 1 : 0.01));
  if (e.key === 'ArrowLeft') setTime(state.time - (e.shiftKey ? 1 : 0.01));
});

// ---- for tests and the console ------------------------------------------------------------------------

window.darwinView = {
  state,
  scene,
  charts,
  colors: Object.fromEntries(Object.entries(COLORS).map(([k, v]) => [k, `#${v.toString(16).padStart(6, '0')}`])),
  get ready() { return state.ready; },
  get time() { return state.time; },
  get row() { return state.row; },
  setTime(t) {
    state.playing = false;
    state.followLive = false;
    $('follow-live').checked = false;
    setTime(t);
    state.forceRender = true;
    step(performance.now());  // draw it now, not at the next animation frame
    return state.time;
  },
  play(speed) {
    if (speed) state.speed = speed;
    state.playing = true;
  },
  pause() { state.playing = false; },
  // The pose as drawn, read back from the robot model (URDF joint names, radians) and its trunk.
  jointAngles() {
    return scene.robot ? Object.fromEntries(scene.servos.map((s) => [s.joint, scene.robot.joints[s.joint].angle])) : null;
  },
  basePose() {
    if (!scene.robot) return null;
    const r = scene.robot;
    return { x: r.position.x, y: r.position.y, z: r.position.z, roll: r.rotation.x, pitch: r.rotation.y, yaw: r.rotation.z };
  },
  linkPoint: (link, p) => scene.linkPoint(link, p),
  chartData: () => charts.data(),
  messages: () => state.messages.map((m) => m.text),
  liveStats: () => state.liveStats,
  // ms from the start of navigation to the first frame with everything, drawn (its pixels done: the fence
  // after it signalled); null until then.
  openMs: () => state.marks.drawn ?? null,
  // ms since the page's navigation began: script (app.js running), scene (WebGL up), charts (built, empty),
  // warm (the warm-up frame sent, Scene.prepare), hello, rows (the first row message), snapshot (all rows in),
  // robot (URDF loaded), ready (all of it in: the first frame is rendered now), firstFrame (render()
  // returned), drawn (its pixels done).
  openMarks: () => ({ script: state.openedAt, ...state.marks }),
  // The WebGL renderer, and how the 3D view is drawn on it.
  renderer: () => `${scene.rendererName}${scene.software ? `: software, no multisampling, ${scene.canvas.width}x${scene.canvas.height} px ` +
    `drawn for ${scene.canvas.clientWidth}x${scene.canvas.clientHeight}` : ''}`,
  plannedSteps: () => scene.planSteps,
  actualSteps: () => scene.actualSteps,
};

requestAnimationFrame(frame);
