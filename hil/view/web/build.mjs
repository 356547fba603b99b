// Bundles darwin-view's page with esbuild: src/main.js (three, urdf-loader, uplot) -> OUT/app.js + app.css,
// src/index.html -> OUT/index.html. Called by the CMake target darwin-view-web after `npm ci` in the build
// tree:   node build.mjs --modules BUILD/hil/view/web/node_modules --out BUILD/hil/view/web/dist
import { createRequire } from 'node:module';
import { copyFileSync, mkdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const arg = (name, fallback) => {
  const i = process.argv.indexOf(name);
  return i > 0 && i + 1 < process.argv.length ? path.resolve(process.argv[i + 1]) : fallback;
};
const modules = arg('--modules', path.join(here, 'node_modules'));
const out = arg('--out', path.join(here, 'dist'));

let esbuild;
try {
  esbuild = createRequire(path.join(modules, '..', 'package.json'))('esbuild');
} catch (e) {
  console.error(`darwin-view-web: esbuild not found under ${modules} (run npm ci there first): ${e.message}`);
  process.exit(1);
}

mkdirSync(out, { recursive: true });
const result = await esbuild.build({
  entryPoints: { app: path.join(here, 'src', 'main.js') },
  bundle: true,
  format: 'esm',
  minify: true,
  sourcemap: true,
  target: ['chrome100', 'firefox100', 'safari15'],
  nodePaths: [modules],
  outdir: out,
  logLevel: 'warning',
  metafile: true,
});
copyFileSync(path.join(here, 'src', 'index.html'), path.join(out, 'index.html'));
const sizes = Object.entries(result.metafile.outputs)
  .filter(([f]) => !f.endsWith('.map'))
  .map(([f, o]) => `${path.basename(f)} ${(o.bytes / 1024).toFixed(0)} KiB`);
console.log(`darwin-view-web: ${sizes.join(', ')} -> ${out}`);
