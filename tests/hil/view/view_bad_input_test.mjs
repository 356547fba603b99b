// darwin-view on bad input: a missing log, a truncated one, one without joint columns, the two logs
// swapped, a port in use, and no page bundle. Each is one clear line in the terminal (stderr), and -
// where darwin-view serves at all - the same line on the page; the exit status after Ctrl-C / SIGTERM
// is 2 for bad input, 3 for the port.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { options, start, startView, browser, recorded, sleep } from './harness.mjs';

const o = options();
const rec = recorded(o);
let chrome;

before(async () => { chrome = await browser(o); });
after(async () => { await chrome?.close(); });

const errorLines = (text) => text.split('\n').filter((l) => /error/.test(l));

// darwin-view on `args`: its one error line (checked against `pattern`), then the page's messages.
async function check(args, pattern, { rowsShown } = {}) {
  const v = await startView(o, args);
  try {
    const lines = errorLines(v.err);
    assert.equal(lines.length, 1, `expected one error line, got:\n${v.err}`);
    assert.match(lines[0], /^darwin-view: error: /);
    assert.match(lines[0], pattern);
    const page = await chrome.newPage();
    await page.setViewport({ width: 640, height: 400 });  // a small page: software WebGL starts faster
    await page.goto(v.url);
    await page.waitForFunction(() => window.darwinView?.ready || document.querySelector('#messages .error'), { timeout: 30000 });
    const shown = await page.evaluate(() => [...document.querySelectorAll('#messages .error')].map((e) => e.textContent));
    assert.deepEqual(shown, [lines[0]], 'the page shows the same line');
    if (rowsShown !== undefined) {
      // The error line can show before the rows have arrived: wait for the data too.
      await page.waitForFunction(() => window.darwinView?.ready, { timeout: 60000 });
      const rows = await page.evaluate(() => window.darwinView.chartData().x.t.length);
      assert.equal(rows, rowsShown);
    }
    await page.close();
    return lines[0];
  } finally {
    const r = await v.stop('SIGTERM');
    assert.equal(r.code, 2, `exit status after bad input: ${JSON.stringify(r)}`);
  }
}

test('a missing log', async () => {
  const missing = path.join(o.out, 'no-such-truth.csv');
  const line = await check([missing], /no-such-truth\.csv: cannot open: No such file or directory/);
  console.log(line);
});

test('a truncated log: the line says where, the complete rows are shown', async () => {
  const text = readFileSync(rec.truth, 'utf8');
  const cut = text.slice(0, text.lastIndexOf('\n', text.length - 2) + 200);  // 200 bytes into the last row
  const file = path.join(o.out, 'truncated.csv');
  writeFileSync(file, cut);
  const rows = text.split('\n').length - 3;  // header, the cut row, the final empty string
  const line = await check([file, rec.walk], new RegExp(`truncated\\.csv:${rows + 2}: the last row is cut off \\(\\d+ of \\d+ cells, no newline\\): the log is truncated; showing the ${rows} complete rows`),
    { rowsShown: rows });
  console.log(line);
});

test('a log without joint columns', async () => {
  const lines = readFileSync(rec.truth, 'utf8').split('\n');
  const names = lines[0].split(',');
  const keep = names.map((n, i) => (n.startsWith('q_') ? -1 : i)).filter((i) => i >= 0);
  const file = path.join(o.out, 'no-joints.csv');
  writeFileSync(file, lines.filter((l) => l).map((l) => keep.map((i) => l.split(',')[i]).join(',')).join('\n') + '\n');
  const line = await check([file], /no-joints\.csv:1: no joint angle columns \(q_R_SHOULDER_PITCH \.\.\. q_HEAD_TILT\)/);
  console.log(line);
});

test('the two logs swapped', async () => {
  const line = await check([rec.walk, rec.truth], /walk\.csv is darwin-walk's log and .*truth\.csv the ground truth: the ground truth comes first/);
  console.log(line);
});

test('no page bundle (node was missing when it was built)', async () => {
  const line = await check([rec.truth, '--web', path.join(o.out, 'no-bundle')], /no page to serve: .*no-bundle\/index\.html is missing/);
  console.log(line);
});

test('a port in use: one line, exit 3', async () => {
  const server = net.createServer(() => {});
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const port = server.address().port;
  try {
    const v = start(o.view, ['--port', String(port), '--assets', o.assets, rec.truth], { cwd: o.out });
    const r = await Promise.race([v.exit, sleep(10000).then(() => null)]);
    if (!r) await v.stop('SIGKILL');
    assert.deepEqual(r, { code: 3, signal: null });
    const lines = v.err.split('\n').filter((l) => l);
    assert.equal(lines.length, 1, v.err);
    assert.match(lines[0], new RegExp(`^darwin-view: error: port ${port} is in use .*--port 0 for any free one$`));
    console.log(lines[0]);
  } finally {
    server.close();
  }
});
