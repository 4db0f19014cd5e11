// Peers of `meshlod terrain` on one terrain-RGB tile or ESRI ASCII grid (.asc without no-data): delatin (greedy
// insertion) and martini (RTIN), run from bench/terrain_peers.sh. Decodes the PNG itself (node's zlib; 8-bit
// RGB/RGBA, non-interlaced) or parses the grid's header and heights, back-fills it to
// (2^k+1)^2 like martini's test helper, writes the grid as an ESRI ASCII grid (x = column, y = -row, the
// georeference meshlod gives PNGs) and every peer mesh as OBJ in the same coordinates, and prints one JSON line
// per run. Usage: node terrain_peers.mjs TILE.png|GRID.asc OUTDIR NODE_MODULES_DIR
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import {pathToFileURL} from 'node:url';

const [tilePath, outDir, modules] = process.argv.slice(2);
const {default: Delatin} = await import(pathToFileURL(path.join(modules, 'delatin/index.js')));
const {default: Martini} = await import(pathToFileURL(path.join(modules, '@mapbox/martini/index.js')));

function decodePng(buf) {
  let pos = 8, width = 0, height = 0, channels = 0;
  const idat = [];
  while (pos < buf.length) {
    const len = buf.readUInt32BE(pos), type = buf.toString('ascii', pos + 4, pos + 8);
    const data = buf.subarray(pos + 8, pos + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[12] !== 0) throw new Error('only 8-bit non-interlaced PNGs');
      channels = {2: 3, 6: 4}[data[9]];
      if (!channels) throw new Error('only RGB / RGBA PNGs');
    } else if (type === 'IDAT') idat.push(data);
    pos += 12 + len;
  }
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels, out = new Uint8Array(height * stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)], line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let i = 0; i < stride; i++) {
      const a = i >= channels ? out[y * stride + i - channels] : 0;
      const b = y > 0 ? out[(y - 1) * stride + i] : 0;
      const c = i >= channels && y > 0 ? out[(y - 1) * stride + i - channels] : 0;
      let v = line[i];
      if (filter === 1) v += a;
      else if (filter === 2) v += b;
      else if (filter === 3) v += (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      out[y * stride + i] = v & 255;
    }
  }
  return {width, height, channels, pixels: out};
}

// {width, height, at(x, y)}: a terrain-RGB PNG, or an ESRI ASCII grid (its six-or-fewer header lines, then rows).
function loadRaster(file) {
  if (file.endsWith('.asc')) {
    const tokens = fs.readFileSync(file, 'utf8').split(/\s+/).filter((t) => t.length);
    const header = {};
    let i = 0;
    while (i < tokens.length && /^[a-z_]+$/i.test(tokens[i])) header[tokens[i].toLowerCase()] = Number(tokens[i + 1]), i += 2;
    if ('nodata_value' in header) throw new Error('grids with no-data are not supported by the peers');
    const width = header.ncols, height = header.nrows, values = tokens.slice(i).map(Number);
    return {width, height, at: (x, y) => values[y * width + x]};
  }
  const png = decodePng(fs.readFileSync(file));
  const p = png.pixels;
  return {width: png.width, height: png.height, at: (x, y) => {
    const k = (y * png.width + x) * png.channels;
    return -10000 + (p[k] * 65536 + p[k + 1] * 256 + p[k + 2]) * 0.1;
  }};
}

const raster = loadRaster(tilePath);
let side = 2;
while (side + 1 < Math.max(raster.width, raster.height)) side *= 2;
const n = side + 1;
const heights = new Float64Array(n * n);
for (let y = 0; y < n; y++) {
  for (let x = 0; x < n; x++) heights[y * n + x] = raster.at(Math.min(x, raster.width - 1), Math.min(y, raster.height - 1));
}
fs.mkdirSync(outDir, {recursive: true});
const gridPath = path.join(outDir, 'grid.asc');
{
  const lines = [`ncols ${n}`, `nrows ${n}`, 'xllcenter 0', `yllcenter ${-(n - 1)}`, 'cellsize 1'];
  for (let y = 0; y < n; y++) lines.push(Array.from(heights.subarray(y * n, (y + 1) * n)).join(' '));
  fs.writeFileSync(gridPath, lines.join('\n') + '\n');
}
console.log(JSON.stringify({grid: gridPath, size: n}));

function writeObj(file, coords, triangles) {
  const out = [];
  for (let i = 0; i < coords.length; i += 2) {
    out.push(`v ${coords[i]} ${-coords[i + 1]} ${heights[coords[i + 1] * n + coords[i]]}`);
  }
  for (let i = 0; i < triangles.length; i += 3) out.push(`f ${triangles[i] + 1} ${triangles[i + 2] + 1} ${triangles[i + 1] + 1}`);
  fs.writeFileSync(file, out.join('\n') + '\n');
}

// Best of `reps` timings of fn in CPU milliseconds (user + system: the machine may be shared, and wall time then
// measures the other processes), and its last result.
function time(fn, reps) {
  let best = Infinity, result;
  for (let i = 0; i < reps; i++) {
    const t0 = process.cpuUsage();
    result = fn();
    const d = process.cpuUsage(t0);
    best = Math.min(best, (d.user + d.system) / 1000);
  }
  return {ms: best, result};
}

const tolerances = [1, 5, 20];
const reps = Number(process.env.REPS || 7);
for (const e of tolerances) {
  const d = time(() => {
    const tin = new Delatin(heights, n, n);
    tin.run(e);
    return tin;
  }, reps);
  const mesh = {coords: d.result.coords, triangles: d.result.triangles};
  const file = path.join(outDir, `delatin_${e}.obj`);
  writeObj(file, mesh.coords, mesh.triangles);
  console.log(JSON.stringify({peer: 'delatin', tolerance: e, threshold: e, faces: mesh.triangles.length / 3,
                              time_ms: d.ms, own_max_error: d.result.getMaxError(), mesh: file}));
}
const martini = new Martini(n);
const terrain32 = new Float32Array(heights);
const build = time(() => martini.createTile(terrain32), reps);
const tile = build.result;
// martini's threshold is not a bound: also emit meshes at lower thresholds so the script can find the
// threshold whose verified error meets each tolerance.
const factors = [1, 0.9, 0.8, 0.7, 0.65, 0.6, 0.55, 0.5, 0.45, 0.4, 0.35, 0.3];
for (const e of tolerances) {
  for (const f of factors) {
    const t = e * f;
    const m = time(() => tile.getMesh(t), reps);
    const file = path.join(outDir, `martini_${e}_${f}.obj`);
    writeObj(file, m.result.vertices, m.result.triangles);
    console.log(JSON.stringify({peer: 'martini', tolerance: e, threshold: t, faces: m.result.triangles.length / 3,
                                time_ms: m.ms, create_tile_ms: build.ms, mesh: file}));
  }
}
