// ctest fixture view_record_walk: records the walk the browser tests look at, as a user would make one:
// darwin-sim --plant ode --clock lockstep --log truth.csv, darwin-walk --clock lockstep --walk 0.1,0,0@3
// --log walk.csv, into OUT/walk/ (about 3 s on this machine).
import path from 'node:path';
import { options, recordWalk, readCsv } from './harness.mjs';

const o = options();
const t0 = Date.now();
const r = await recordWalk(o, path.join(o.out, 'walk'));
const truth = readCsv(r.truth), walk = readCsv(r.walk);
console.log(`recorded ${truth.rows} ground-truth rows (t ${truth.cols.t[0]}..${truth.cols.t.at(-1)} s) and ` +
  `${walk.rows} darwin-walk rows in ${Date.now() - t0} ms -> ${path.dirname(r.truth)}`);
if (truth.rows < 500 || walk.rows < 300) {
  console.error('too few rows');
  process.exit(1);
}
