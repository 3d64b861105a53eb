// The current row's wrist paths in 3D: before inflection (dashed, grey) and after (solid, coloured).
import { Group } from 'three';
import { Line2 } from 'three/addons/lines/Line2.js';
import { LineGeometry } from 'three/addons/lines/LineGeometry.js';
import { LineMaterial } from 'three/addons/lines/LineMaterial.js';
import { readAccessor } from './glb.js';

const COLOURS = { dom: '#e8590c', ndom: '#1c7ed6' };

/**
 * The server's paths answer (POST /api/realize?format=paths: {hand_paths: [{row, side: "dom" | "ndom",
 * times, before, after}]}, points [[x, y, z], ...]) as Map row -> {dom: {before, after}, ndom: {...}}
 * of flat Float32Arrays (null where a path is missing or too short to draw).
 */
export function normalisePaths(data) {
  const out = new Map();
  for (const p of data?.hand_paths || []) {
    if (!p || !['dom', 'ndom'].includes(p.side)) continue;
    const before = flat(p.before);
    const after = flat(p.after);
    if (!before && !after) continue;
    if (!out.has(p.row)) out.set(p.row, {});
    out.get(p.row)[p.side] = { before, after };
  }
  return out;
}

/**
 * The hand paths of an edit's GLB (POST /api/edit?paths=1; parseGlb's {json, bin}), binary as
 * converter/writers/handpaths.py writes them: root extras.hand_paths {after, before: accessors,
 * paths: [{row, side, count, after, before?}]} (element offsets). The same Map as normalisePaths, of
 * views into two arrays (read once, no copy per path); null when the GLB has no paths.
 */
export function readHandPaths(gltf) {
  const data = gltf?.json?.extras?.hand_paths;
  if (!data || !Array.isArray(data.paths)) return null;
  const read = (k) => (Number.isInteger(k) && gltf.json.accessors?.[k] ? readAccessor(gltf, k) : new Float32Array(0));
  const after = read(data.after);
  const before = read(data.before);
  const points = (arr, at, n) => {
    if (!Number.isInteger(at) || !(n >= 2) || (at + n) * 3 > arr.length) return null;
    const view = arr.subarray(at * 3, (at + n) * 3);
    return view.every(Number.isFinite) ? view : null;
  };
  const out = new Map();
  for (const p of data.paths) {
    if (!p || !['dom', 'ndom'].includes(p.side)) continue;
    const a = points(after, p.after, p.count);
    const b = 'before' in p ? points(before, p.before, p.count) : a;
    if (!a && !b) continue;
    if (!out.has(p.row)) out.set(p.row, {});
    out.get(p.row)[p.side] = { before: b, after: a };
  }
  return out;
}

function flat(points) {
  if (!Array.isArray(points) || points.length === 0) return null;
  const arr = Array.isArray(points[0]) ? points.flat() : points;
  const nums = Float32Array.from(arr, Number);
  return nums.length >= 6 && nums.every(Number.isFinite) ? nums : null;
}

export class HandPaths {
  constructor(scene) {
    this.group = new Group();
    this.group.renderOrder = 10;
    this.group.visible = false;
    scene.add(this.group);
    this.paths = new Map();
    this._row = null;
    this._visible = false;
    this._materials = new Map(); // one per look, kept: a new material is a new shader program to compile
  }

  /** data: the paths answer (normalisePaths), or a Map row -> sides already read (readHandPaths). */
  setData(data) {
    this.paths = data instanceof Map ? data : normalisePaths(data);
    this._row = null;
  }

  get visible() { return this._visible; }
  set visible(on) { this._visible = on; this.group.visible = on; this._row = null; }

  /** Shows the paths of the first active row that has some (nothing when hidden). */
  update(activeRows) {
    if (!this._visible) return;
    const row = activeRows.map((r) => r.row).find((r) => this.paths.has(r)) ?? null;
    if (row === this._row) return;
    this._row = row;
    this._clear();
    const sides = row === null ? {} : this.paths.get(row);
    for (const [side, { before, after }] of Object.entries(sides)) {
      const moved = before && before !== after
        && !(after && before.length === after.length && before.every((v, i) => Math.abs(v - after[i]) < 1e-4));
      if (moved) this._line(before, { color: '#5c6470', dashed: true, dashSize: 0.012, gapSize: 0.008, opacity: 0.85 });
      if (after) this._line(after, { color: COLOURS[side], dashed: false, opacity: 1 });
    }
  }

  get shownRow() { return this._row; }

  /** A screen-space 3 px line drawn over the body (the path may pass behind it). */
  _line(points, { color, dashed, dashSize = 1, gapSize = 0, opacity }) {
    const geometry = new LineGeometry();
    geometry.setPositions(points);
    const key = `${color} ${dashed}`;
    if (!this._materials.has(key)) {
      this._materials.set(key, new LineMaterial({ color, linewidth: 3, dashed, dashSize, gapSize, transparent: true,
        opacity, depthTest: false, worldUnits: false }));
    }
    const line = new Line2(geometry, this._materials.get(key));
    if (dashed) line.computeLineDistances();
    line.renderOrder = 10;
    line.frustumCulled = false;
    this.group.add(line);
  }

  _clear() {
    for (const line of [...this.group.children]) {
      line.geometry.dispose();
      this.group.remove(line);
    }
  }

  dispose() {
    this._clear();
    for (const m of this._materials.values()) m.dispose();
    this._materials.clear();
    this.group.removeFromParent();
  }
}
