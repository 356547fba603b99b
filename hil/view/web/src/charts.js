// The charts beside the 3D view: ZMP reference (darwin-walk), true CoP and true COM (ground truth) in x and
// in y against the ground truth's time, uPlot. A line marks the current time; a click moves it there;
// events are drawn as vertical lines (falls red).
import uPlot from 'uplot';

const SERIES = [
  { key: 'zmp', label: 'ZMP ref', stroke: '#b5179e', width: 1.5 },
  { key: 'cop', label: 'CoP (true)', stroke: '#d62828', width: 1 },
  { key: 'com', label: 'COM (true)', stroke: '#222222', width: 1.5 },
];
const EVENT_COLOR = { fall: '#d00000', push_start: '#e0a000', push_end: '#e0a000' };

export class Charts {
  constructor(elements, onPick) {
    this.onPick = onPick;
    this.events = [];
    this.time = 0;
    this.zoomed = false;  // the user dragged a range: kept when data arrive, until a double click
    this.x = [];
    this.byAxis = { x: { zmp: [], cop: [], com: [] }, y: { zmp: [], cop: [], com: [] } };
    this.plots = elements.map((el, i) => this.make(el, i === 0 ? 'x' : 'y'));
    this.resize();
    new ResizeObserver(() => this.resize()).observe(elements[0].parentElement);
  }

  make(el, axis) {
    const self = this;
    const opts = {
      width: 400,
      height: 200,
      title: `${axis} (m) against time (s)`,
      cursor: { sync: { key: 'darwin-view' }, drag: { x: true, y: false } },
      scales: { x: { time: false } },
      axes: [{}, { size: 55 }],
      series: [{ label: 't' }, ...SERIES.map((s) => ({ label: `${s.label} ${axis}`, stroke: s.stroke, width: s.width, spanGaps: false }))],
      hooks: {
        draw: [(u) => self.drawEvents(u)],
        setSelect: [(u) => {
          if (u.select.width > 0) {
            self.zoomed = true;
            u.setScale('x', { min: u.posToVal(u.select.left, 'x'), max: u.posToVal(u.select.left + u.select.width, 'x') });
            u.setSelect({ width: 0, height: 0 }, false);
          }
        }],
      },
    };
    const u = new uPlot(opts, [[], [], [], []], el);
    u.axis = axis;
    const line = document.createElement('div');
    line.className = 'time-line';
    u.over.appendChild(line);
    u.timeLine = line;
    u.over.addEventListener('click', (e) => {
      const t = u.posToVal(e.offsetX, 'x');
      if (Number.isFinite(t)) this.onPick(t);
    });
    u.over.addEventListener('dblclick', () => this.resetZoom());
    return u;
  }

  resize() {
    for (const u of this.plots) {
      const el = u.root.parentElement;
      u.setSize({ width: Math.max(200, el.clientWidth), height: Math.max(120, el.clientHeight - 64) });
    }
    this.setTime(this.time);
  }

  resetZoom() {
    this.zoomed = false;
    for (const u of this.plots) {
      const x = u.data[0];
      if (x.length) u.setScale('x', { min: x[0], max: x[x.length - 1] });
    }
  }

  // x: ground-truth t; per axis the three series (plain arrays, null where there is no value). The charts
  // keep these arrays: append() and refresh() then change them in place (live: no copy of the history).
  setData(x, byAxis, keepZoom) {
    this.x = x;
    this.byAxis = byAxis;
    for (const u of this.plots) {
      const s = byAxis[u.axis];
      u.setData([x, s.zmp, s.cop, s.com], !keepZoom || !this.zoomed);
    }
    this.setTime(this.time);
  }

  // After rows were pushed onto (or values changed in) the arrays given to setData: redraw, the x range
  // following the data unless the user zoomed in.
  refresh() {
    for (const u of this.plots) {
      const s = this.byAxis[u.axis];
      u.setData([this.x, s.zmp, s.cop, s.com], !this.zoomed);
    }
    this.setTime(this.time);
  }

  setEvents(events) {
    this.events = events;
    for (const u of this.plots) u.redraw(false, false);
  }

  drawEvents(u) {
    const ctx = u.ctx;
    const { top, height } = u.bbox;
    ctx.save();
    for (const [t, kind] of this.events) {
      const x = Math.round(u.valToPos(t, 'x', true));
      if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) continue;
      ctx.strokeStyle = EVENT_COLOR[kind] || '#888';
      ctx.lineWidth = kind === 'fall' ? 3 : 1.5;
      ctx.setLineDash(kind === 'fall' ? [] : [4, 3]);
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + height);
      ctx.stroke();
    }
    ctx.restore();
  }

  setTime(t) {
    this.time = t;
    for (const u of this.plots) {
      const x = u.valToPos(t, 'x');
      u.timeLine.style.display = Number.isFinite(x) && x >= 0 && x <= u.over.clientWidth ? '' : 'none';
      if (Number.isFinite(x)) u.timeLine.style.left = `${x - 1}px`;
    }
  }

  // For tests and the console: what the charts hold.
  data() {
    return Object.fromEntries(this.plots.map((u) => [u.axis, {
      t: Array.from(u.data[0]),
      ...Object.fromEntries(SERIES.map((s, i) => [s.key, Array.from(u.data[i + 1])])),
    }]));
  }
}
