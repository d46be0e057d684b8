// FAP values -> morph weights and rigid rotations, exactly as facedrive's C++ player computes them
// (afm::FapBlender, docs/afm-format.md "Playback"), driven only by what the AFM file carries in
// meshes[0].extras.facedrive: the targets with their FAP and reference value, the viseme/expression
// definitions, the eye rigs, and the "playback" block (lip pair fills, rotation FAPs per rigid part with
// their axes, radians per unit). No table of the mapping lives here. Pure: no three.js, no DOM.
import { FAP_COUNT } from './fap_file.js';

export class AfmError extends Error {}

// RUNS ([[first, count], ...]) -> vertex indices.
export function decodeRuns(runs) {
  const out = [];
  for (const [first, count] of runs || []) for (let i = 0; i < count; ++i) out.push(first + i);
  return out;
}

function quatMultiply(a, b) {
  const [ax, ay, az, aw] = a;
  const [bx, by, bz, bw] = b;
  return [
    aw * bx + ax * bw + ay * bz - az * by,
    aw * by - ax * bz + ay * bw + az * bx,
    aw * bz + ax * by - ay * bx + az * bw,
    aw * bw - ax * bx - ay * by - az * bz,
  ];
}

// The rotation by `radians` about the unit `axis`, as [x, y, z, w].
function axisAngle(axis, radians) {
  if (radians === 0) return [0, 0, 0, 1];
  const s = Math.sin(radians / 2);
  return [axis[0] * s, axis[1] * s, axis[2] * s, Math.cos(radians / 2)];
}

const clamp = (v, lo, hi) => Math.min(Math.max(v, lo), hi);

export class FapMapping {
  // `facedrive`: meshes[0].extras.facedrive of an AFM; `source` names the file in errors.
  constructor(facedrive, source = 'head') {
    const fail = (what) => {
      throw new AfmError(`${source}: ${what}`);
    };
    if (!facedrive || facedrive.format !== 'facedrive-afm') fail('meshes[0].extras.facedrive is missing: not a facedrive AFM (build one with `facedrive build-head`)');
    if (!(facedrive.version <= 2)) fail(`AFM format version ${facedrive.version} is newer than this player (2)`);
    const playback = facedrive.playback;
    if (!playback || !Array.isArray(playback.rigid) || !Array.isArray(playback.lip_pair_fills) || !(playback.radians_per_unit > 0)) {
      fail('meshes[0].extras.facedrive.playback is missing or incomplete: the file was written by an older facedrive; rebuild it with `facedrive build-head`');
    }
    if (!Array.isArray(facedrive.targets)) fail('meshes[0].extras.facedrive.targets is missing');
    this.targets = facedrive.targets.map((t, k) => {
      if (!Number.isInteger(t.fap) || t.fap < 1 || t.fap > FAP_COUNT || !Number.isFinite(t.reference_value) || t.reference_value === 0) {
        fail(`target ${k} has a bad FAP number or reference value`);
      }
      return { fap: t.fap, name: t.name, referenceValue: t.reference_value };
    });
    // FAP -> target for positive / negative values: its own direction's, else the other one's.
    this.positiveTarget = new Int32Array(FAP_COUNT + 1).fill(-1);
    this.negativeTarget = new Int32Array(FAP_COUNT + 1).fill(-1);
    for (let fap = 1; fap <= FAP_COUNT; ++fap) {
      this.positiveTarget[fap] = this.findTarget(fap, 1);
      this.negativeTarget[fap] = this.findTarget(fap, -1);
    }
    this.visemes = facedrive.visemes || [];
    this.expressions = facedrive.expressions || [];
    this.lipPairFills = playback.lip_pair_fills;
    this.radiansPerUnit = playback.radians_per_unit;
    const eyes = facedrive.eyes || {};
    this.eyeVertices = { left_eye: decodeRuns(eyes.left && eyes.left.vertices), right_eye: decodeRuns(eyes.right && eyes.right.vertices) };
    this.eyeCentres = { left_eye: (eyes.left && eyes.left.centre) || [0, 0, 0], right_eye: (eyes.right && eyes.right.centre) || [0, 0, 0] };
    this.headPivot = facedrive.head_pivot || [0, 0, 0];
    this.fdp = facedrive.fdp || {};
    this.rigid = playback.rigid.map((r) => {
      if (!Array.isArray(r.faps) || !Array.isArray(r.axes) || r.faps.length !== r.axes.length) fail(`playback.rigid entry '${r.part}' is malformed`);
      const rig = r.part === 'head' ? true : (this.eyeVertices[r.part] || []).length > 0;
      return { part: r.part, faps: r.faps, axes: r.axes, rig };
    });
    this.rotationFaps = new Set(this.rigid.flatMap((r) => r.faps));
    this.values = new Float64Array(FAP_COUNT + 1); // scratch, index = FAP number
  }

  // Like FaceModel::find_target: the first target of `fap` made for values of this sign, else the last
  // target of `fap` of the other sign, else -1.
  findTarget(fap, value) {
    let any = -1;
    for (let i = 0; i < this.targets.length; ++i) {
      if (this.targets[i].fap !== fap) continue;
      if ((this.targets[i].referenceValue < 0) === (value < 0)) return i;
      any = i;
    }
    return any;
  }

  addCombination(list, index, scale) {
    if (index === 0 || scale === 0) return;
    const c = list.find((x) => x.index === index);
    if (!c) return;
    for (const [fap, value] of c.faps) if (fap >= 3 && fap <= FAP_COUNT) this.values[fap] += scale * value;
  }

  // The pose of a frame (fap_file.js frame layout): weights (Float32Array, one per target, float sums
  // like the C++ player's), rotations [x, y, z, w] for 'head', 'left_eye', 'right_eye', and the FAPs
  // with a value this head cannot show.
  pose(frame) {
    const v = this.values;
    v.fill(0);
    for (let f = 3; f <= FAP_COUNT; ++f) v[f] = frame.values[f - 1];
    for (const [from, to] of this.lipPairFills) {
      if (frame.mask[from - 1] && !frame.mask[to - 1]) v[to] = v[from];
    }
    if (frame.mask[0]) {
      const [s1, s2, blend] = frame.viseme;
      const b = clamp(blend, 0, 63) / 63;
      this.addCombination(this.visemes, s1, b);
      this.addCombination(this.visemes, s2, 1 - b);
    }
    if (frame.mask[1]) {
      const [s1, i1, s2, i2] = frame.expression;
      this.addCombination(this.expressions, s1, clamp(i1, 0, 63) / 63);
      this.addCombination(this.expressions, s2, clamp(i2, 0, 63) / 63);
    }
    const missing = [];
    const rotations = {};
    for (const r of this.rigid) {
      let q = [0, 0, 0, 1];
      r.faps.forEach((fap, i) => {
        const value = v[fap];
        const useRig = this.positiveTarget[fap] < 0 && r.rig;
        if (value !== 0 && this.positiveTarget[fap] < 0 && !r.rig) missing.push(fap);
        q = quatMultiply(q, axisAngle(r.axes[i], useRig ? value * this.radiansPerUnit : 0));
      });
      rotations[r.part] = q;
    }
    const weights = new Float32Array(this.targets.length);
    for (let f = 3; f <= FAP_COUNT; ++f) {
      const value = v[f];
      const t = value < 0 ? this.negativeTarget[f] : this.positiveTarget[f];
      if (value === 0 || (t < 0 && this.rotationFaps.has(f))) continue;
      if (t < 0) {
        missing.push(f);
        continue;
      }
      weights[t] = Math.fround(weights[t] + Math.fround(value / this.targets[t].referenceValue));
    }
    return { weights, rotations, missing };
  }
}
