// manifold_csg.mjs - the manifold library's booleans (npm package
// manifold-3d, WebAssembly, one thread), the peer of tests/bench/csg.sh.
//
//   node manifold_csg.mjs union|intersection|difference A B [-o OUT.ply]
//        [--modules DIR]
//
// DIR is the prefix manifold-3d was installed under (npm install --prefix
// DIR manifold-3d: DIR/node_modules/manifold-3d), default $CG_MANIFOLD_DIR.
// A and B are binary little-endian PLY (float or double x y z; a face list
// of any integer types; polygons fan-triangulated) or ASCII OFF.  Manifold
// holds positions as float32: inputs with float32 positions (csg_inputs.py
// writes them so) are read exactly.
//
// Prints one JSON line on stdout:
//   {"op":..,"faces":F,"vertices":V,"volume":X,"status":"NoError",
//    "seconds":OP,"cpu_seconds":C,"build_seconds":B,"read_seconds":R,"init_seconds":I,
//    "process_seconds":P,"version":"3.5.4"}
// seconds = the boolean alone: a.add(b) / a.intersect(b) / a.subtract(b)
// and its evaluation (Manifold's booleans are lazy; numTri() forces them);
// build_seconds = both `new Manifold(mesh)` (manifoldness check, halfedges,
// its own sort) before it; cpu_seconds = the process's user + system time
// over the boolean (process.cpuUsage; the figure load moves least); init =
// loading the WebAssembly module; process = from the script's start to the
// end of writing.  faces = numTri() of the
// result, volume = volume().  Exit 0 ok, 1 the boolean failed (status not
// NoError), 2 usage, 3 unreadable or not manifold input.
import { readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { performance } from 'node:perf_hooks';

const t0 = performance.now();
const die = (code, msg) => { process.stderr.write(`manifold_csg: ${msg}\n`); process.exit(code); };
const usage = () => die(2, 'usage: node manifold_csg.mjs union|intersection|difference A B [-o OUT.ply] [--modules DIR]');

let out = null, modules = process.env.CG_MANIFOLD_DIR || null;
const pos = [];
const argv = process.argv.slice(2);
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === '-o' && i + 1 < argv.length) out = argv[++i];
  else if (argv[i] === '--modules' && i + 1 < argv.length) modules = argv[++i];
  else if (argv[i].startsWith('-')) usage();
  else pos.push(argv[i]);
}
if (pos.length !== 3 || !['union', 'intersection', 'difference'].includes(pos[0])) usage();
if (!modules) die(2, 'no manifold-3d: --modules DIR or CG_MANIFOLD_DIR (npm install --prefix DIR manifold-3d)');
const [op, pa, pb] = pos;

// ---- readers -------------------------------------------------------------
const SIZES = { char: 1, int8: 1, uchar: 1, uint8: 1, short: 2, int16: 2, ushort: 2, uint16: 2,
  int: 4, int32: 4, uint: 4, uint32: 4, float: 4, float32: 4, double: 8, float64: 8 };
function getter(dv, type) {
  switch (type) {
    case 'char': case 'int8': return (o) => dv.getInt8(o);
    case 'uchar': case 'uint8': return (o) => dv.getUint8(o);
    case 'short': case 'int16': return (o) => dv.getInt16(o, true);
    case 'ushort': case 'uint16': return (o) => dv.getUint16(o, true);
    case 'int': case 'int32': return (o) => dv.getInt32(o, true);
    case 'uint': case 'uint32': return (o) => dv.getUint32(o, true);
    case 'float': case 'float32': return (o) => dv.getFloat32(o, true);
    case 'double': case 'float64': return (o) => dv.getFloat64(o, true);
    default: return null;
  }
}

function readPly(path, buf) {
  const headEnd = buf.indexOf('end_header\n');
  if (headEnd < 0) die(3, `${path}: no PLY header end`);
  const lines = buf.subarray(0, headEnd).toString('latin1').split('\n');
  if (!lines.some((l) => l.trim() === 'format binary_little_endian 1.0')) die(3, `${path}: only binary little-endian PLY`);
  const elems = [];
  for (const l of lines) {
    const w = l.trim().split(/\s+/);
    if (w[0] === 'element') elems.push({ name: w[1], count: parseInt(w[2], 10), props: [] });
    else if (w[0] === 'property' && elems.length) {
      if (w[1] === 'list') elems.at(-1).props.push({ list: true, ctype: w[2], itype: w[3], name: w[4] });
      else elems.at(-1).props.push({ list: false, type: w[1], name: w[2] });
    }
  }
  const dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  let off = headEnd + 'end_header\n'.length;
  let verts = null; const tris = [];
  for (const e of elems) {
    if (e.name === 'vertex') {
      const ix = ['x', 'y', 'z'].map((n) => e.props.findIndex((p) => p.name === n));
      if (ix.some((k) => k < 0) || e.props.some((p) => p.list)) die(3, `${path}: vertex needs x y z and no lists`);
      const offs = []; let stride = 0;
      for (const p of e.props) { offs.push(stride); stride += SIZES[p.type] || die(3, `${path}: type ${p.type}`); }
      const g = ix.map((k) => getter(dv, e.props[k].type));
      verts = new Float32Array(3 * e.count);
      if (off + stride * e.count > buf.length) die(3, `${path}: truncated vertices`);
      for (let i = 0; i < e.count; i++, off += stride)
        for (let c = 0; c < 3; c++) verts[3 * i + c] = g[c](off + offs[ix[c]]);
    } else {
      for (let i = 0; i < e.count; i++) {
        for (const p of e.props) {
          if (!p.list) { off += SIZES[p.type]; continue; }
          const n = getter(dv, p.ctype)(off); off += SIZES[p.ctype];
          const gi = getter(dv, p.itype), s = SIZES[p.itype];
          if (e.name === 'face' && (p.name === 'vertex_indices' || p.name === 'vertex_index')) {
            const f0 = gi(off);
            for (let k = 1; k + 1 < n; k++) tris.push(f0, gi(off + k * s), gi(off + (k + 1) * s));
          }
          off += n * s;
        }
        if (off > buf.length) die(3, `${path}: truncated faces`);
      }
    }
  }
  if (!verts) die(3, `${path}: no vertices`);
  return { verts, tris: Uint32Array.from(tris) };
}

function readOff(path, buf) {
  const tok = buf.toString('latin1').replace(/#[^\n]*/g, ' ').split(/\s+/).filter((s) => s.length);
  if (tok[0] !== 'OFF') die(3, `${path}: not OFF`);
  const nv = +tok[1], nf = +tok[2];
  let k = 4;
  const verts = new Float32Array(3 * nv);
  for (let i = 0; i < 3 * nv; i++) verts[i] = +tok[k++];
  const tris = [];
  for (let i = 0; i < nf; i++) {
    const n = +tok[k++]; const f = [];
    for (let j = 0; j < n; j++) f.push(+tok[k++]);
    for (let j = 1; j + 1 < n; j++) tris.push(f[0], f[j], f[j + 1]);
  }
  return { verts, tris: Uint32Array.from(tris) };
}

function readMesh(path) {
  let buf;
  try { buf = readFileSync(path); } catch (e) { die(3, `cannot read ${path}`); }
  return buf.subarray(0, 3).toString() === 'ply' ? readPly(path, buf) : readOff(path, buf);
}

function writePly(path, mesh) {
  const np = mesh.numProp, nv = mesh.numVert, nt = mesh.numTri;
  const head = Buffer.from('ply\nformat binary_little_endian 1.0\n' +
    `element vertex ${nv}\nproperty float x\nproperty float y\nproperty float z\n` +
    `element face ${nt}\nproperty list uchar int vertex_indices\nend_header\n`, 'latin1');
  const body = Buffer.alloc(12 * nv + 13 * nt);
  for (let i = 0; i < nv; i++)
    for (let c = 0; c < 3; c++) body.writeFloatLE(mesh.vertProperties[np * i + c], 12 * i + 4 * c);
  let o = 12 * nv;
  for (let t = 0; t < nt; t++) {
    body.writeUInt8(3, o); o += 1;
    for (let c = 0; c < 3; c++, o += 4) body.writeInt32LE(mesh.triVerts[3 * t + c], o);
  }
  writeFileSync(path, Buffer.concat([head, body]));
}

// ---- the run -------------------------------------------------------------
const modDir = join(resolve(modules), 'node_modules', 'manifold-3d');
let Module, version = '?';
try {
  Module = (await import(pathToFileURL(join(modDir, 'manifold.js')).href)).default;
  version = JSON.parse(readFileSync(join(modDir, 'package.json'), 'utf8')).version;
} catch (e) { die(2, `cannot load manifold-3d from ${modDir}: ${e.message}`); }
const t1 = performance.now();
const wasm = await Module();
wasm.setup();
const { Manifold, Mesh } = wasm;
const t2 = performance.now();
const A = readMesh(pa), B = readMesh(pb);
const t3 = performance.now();
const ma = new Manifold(new Mesh({ numProp: 3, vertProperties: A.verts, triVerts: A.tris }));
const mb = new Manifold(new Mesh({ numProp: 3, vertProperties: B.verts, triVerts: B.tris }));
for (const [m, p] of [[ma, pa], [mb, pb]])
  if (m.status() !== 'NoError') die(3, `${p}: not a manifold (${m.status()})`);
const t4 = performance.now();
const c4 = process.cpuUsage();
const r = op === 'union' ? ma.add(mb) : op === 'intersection' ? ma.intersect(mb) : ma.subtract(mb);
const faces = r.numTri();          // forces the lazy boolean
const t5 = performance.now();
const c5 = process.cpuUsage(c4);
const status = r.status();
const volume = r.volume();
const vertices = r.numVert();
if (out) writePly(out, r.getMesh());
const t6 = performance.now();
const s = (a, b) => +((b - a) / 1000).toFixed(6);
process.stdout.write(JSON.stringify({ op, faces, vertices, volume, status, seconds: s(t4, t5),
  cpu_seconds: +((c5.user + c5.system) / 1e6).toFixed(6), build_seconds: s(t3, t4), read_seconds: s(t2, t3), init_seconds: s(t1, t2),
  process_seconds: s(t0, t6), version }) + '\n');
process.exit(status === 'NoError' ? 0 : 1);
