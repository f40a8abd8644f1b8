// The runtime maths of the paper, Eq. 4-8, in plain JavaScript: no three.js, no DOM.
//
// It mirrors the Python library (wrinkles.animate, wrinkles.rig.bones) and the desktop shader
// (render/shaders/face.glsl); tests/test_js.py holds them together on exported fixtures. Arrays
// are flat typed arrays: positions (J * 3), matrices column-major (16 each, as three.js and glTF).

/** Eq. 6: (cos(pi (1 + x)) + 1) / 2, from 0 at 0 to 1 at 1, x clamped to [0, 1] first. */
export function theta(x) {
  const t = Math.min(Math.max(x, 0), 1);
  return (Math.cos(Math.PI * (1 + t)) + 1) / 2;
}

const clip01 = (x) => Math.min(Math.max(x, 0), 1);

/** The named modulation curves (Eq. 6 is `theta`), as the Python library's `ANALYTIC`. */
export const CURVES = {
  theta,
  linear: (x) => clip01(x),
  smoothstep: (x) => { const t = clip01(x); return t * t * (3 - 2 * t); },
  'ease-in': (x) => { const t = clip01(x); return t * t; },
  'ease-out': (x) => { const t = clip01(x); return 1 - (1 - t) * (1 - t); },
};

/**
 * A curve from its glb form: a name of CURVES, or a sampled table {x: [...], y: [...]} (x
 * increasing; linear between the samples, clamped to [0, 1]). Throws on anything else.
 */
export function makeCurve(spec) {
  if (typeof spec === 'string') {
    if (!(spec in CURVES)) throw new Error(`unknown curve ${JSON.stringify(spec)} (use one of: ${Object.keys(CURVES).join(', ')}, or a table)`);
    return CURVES[spec];
  }
  const xs = spec && spec.x, ys = spec && spec.y;
  const numbers = (a) => Array.isArray(a) && a.length >= 2 && a.every((v) => typeof v === 'number' && Number.isFinite(v));
  if (!numbers(xs) || !numbers(ys) || xs.length !== ys.length) throw new Error('curve table: needs x and y, two or more finite numbers each, of one length');
  for (let i = 1; i < xs.length; i++) if (!(xs[i] > xs[i - 1])) throw new Error('curve table: x must increase');
  return (v) => {
    const t = clip01(v);
    if (t <= xs[0]) return clip01(ys[0]);
    if (t >= xs[xs.length - 1]) return clip01(ys[ys.length - 1]);
    let i = 1;
    while (xs[i] < t) i++;
    const f = (t - xs[i - 1]) / (xs[i] - xs[i - 1]);
    return clip01(ys[i - 1] + f * (ys[i] - ys[i - 1]));
  };
}

const SMALL = 1e-12; // |AC|^2 below this: the bone says nothing about the pose (the Python SMALL)

/**
 * Eq. 4 with its constant part done once: alpha_kj = clamp(dot(AB, AC) / |AC|^2, 0, 1), with
 * AB = current_j - neutral_j and AC = reference_kj - neutral_j; 0 where |AC| is about 0.
 * `neutral`: J * 3 positions; `reference`: one J * 3 array per reference pose.
 */
export class BoneInfluence {
  constructor(neutral, reference) {
    this.neutral = Float64Array.from(neutral);
    this.joints = this.neutral.length / 3;
    this.ac = reference.map((r) => Float64Array.from(r, (v, i) => v - this.neutral[i]));
    this.invLen2 = this.ac.map((ac) => {
      const out = new Float64Array(this.joints);
      for (let j = 0; j < this.joints; j++) {
        const l2 = ac[3 * j] ** 2 + ac[3 * j + 1] ** 2 + ac[3 * j + 2] ** 2;
        out[j] = l2 > SMALL ? 1 / l2 : 0;
      }
      return out;
    });
  }

  /** Alpha for the current positions (J * 3): one Float64Array of J per reference pose. */
  alpha(current) {
    return this.ac.map((ac, k) => {
      const out = new Float64Array(this.joints);
      const inv = this.invLen2[k];
      for (let j = 0; j < this.joints; j++) {
        const d = (current[3 * j] - this.neutral[3 * j]) * ac[3 * j]
          + (current[3 * j + 1] - this.neutral[3 * j + 1]) * ac[3 * j + 1]
          + (current[3 * j + 2] - this.neutral[3 * j + 2]) * ac[3 * j + 2];
        out[j] = clip01(d * inv[j]);
      }
      return out;
    });
  }
}

/** Eq. 4 in one call: alpha (K arrays of J) from neutral, current (J * 3) and reference (K of J * 3). */
export function boneInfluence(neutral, current, reference) {
  return new BoneInfluence(neutral, reference).alpha(current);
}

/**
 * Eq. 5 on the CPU (the plugin does it in the vertex shader): each vertex's coefficient for each
 * reference pose, clamp(sum over its joints of lambda * curve(alpha_kj), 0, 1). `joints`,
 * `weights`: V * 4; mode 'paper' (lambda 1 where the weight is positive, a joint listed twice
 * counting once) or 'weighted' (lambda the weight). Returns one Float64Array of V per pose.
 */
export function vertexCoefficients(alpha, joints, weights, mode = 'paper', curve = theta) {
  if (mode !== 'paper' && mode !== 'weighted') throw new Error(`unknown mode ${JSON.stringify(mode)}`);
  const eased = alpha.map((a) => Float64Array.from(a, curve));
  const v = joints.length / 4;
  return eased.map((e) => {
    const out = new Float64Array(v);
    for (let i = 0; i < v; i++) {
      let beta = 0;
      for (let s = 0; s < 4; s++) {
        const w = weights[4 * i + s], j = joints[4 * i + s];
        if (!(w > 0)) continue;
        let repeated = false;
        for (let t = 0; t < s; t++) if (joints[4 * i + t] === j && weights[4 * i + t] > 0) repeated = true;
        const lambda = mode === 'paper' ? (repeated ? 0 : 1) : w;
        beta += lambda * e[j];
      }
      out[i] = clip01(beta);
    }
    return out;
  });
}

/** The inverse of a rigid-or-scaled affine 4x4 (column-major, 16 numbers). */
export function invertAffine(m) {
  const [a, b, c, , d, e, f, , g, h, i] = m; // columns: (a b c) (d e f) (g h i)
  const det = a * (e * i - f * h) - d * (b * i - c * h) + g * (b * f - c * e);
  if (!(Math.abs(det) > 1e-300)) throw new Error('the head bone has a singular transform (a scale of 0?)');
  const r = [
    (e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det,
    (f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det,
    (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det,
  ];
  const t = [m[12], m[13], m[14]];
  const out = new Float64Array(16);
  for (let col = 0; col < 3; col++) for (let row = 0; row < 3; row++) out[4 * col + row] = r[3 * col + row];
  for (let row = 0; row < 3; row++) out[12 + row] = -(out[row] * t[0] + out[4 + row] * t[1] + out[8 + row] * t[2]);
  out[15] = 1;
  return out;
}

/**
 * Bone positions in the head bone's frame (as wrinkles.rig.bones.bone_positions): `worlds`, one
 * column-major 4x4 per joint (concatenated, J * 16); `headWorld` the head's; mode 'origin' (the
 * joint origin, as the paper) or 'tail' (each joint's `tails[j]` offset, J * 3, in its own frame).
 * Returns J * 3.
 */
export function positionsInHead(worlds, headWorld, mode = 'origin', tails = null) {
  if (mode !== 'origin' && mode !== 'tail') throw new Error(`unknown bone position ${JSON.stringify(mode)}`);
  if (mode === 'tail' && !tails) throw new Error('tail positions need tail offsets');
  const inv = invertAffine(headWorld);
  const n = worlds.length / 16;
  const out = new Float64Array(3 * n);
  for (let j = 0; j < n; j++) {
    const w = worlds.subarray ? worlds.subarray(16 * j, 16 * j + 16) : worlds.slice(16 * j, 16 * j + 16);
    let px = w[12], py = w[13], pz = w[14];
    if (mode === 'tail') {
      const tx = tails[3 * j], ty = tails[3 * j + 1], tz = tails[3 * j + 2];
      px += w[0] * tx + w[4] * ty + w[8] * tz;
      py += w[1] * tx + w[5] * ty + w[9] * tz;
      pz += w[2] * tx + w[6] * ty + w[10] * tz;
    }
    out[3 * j] = inv[0] * px + inv[4] * py + inv[8] * pz + inv[12];
    out[3 * j + 1] = inv[1] * px + inv[5] * py + inv[9] * pz + inv[13];
    out[3 * j + 2] = inv[2] * px + inv[6] * py + inv[10] * pz + inv[14];
  }
  return out;
}

const unit = (v) => { const l = Math.hypot(v[0], v[1], v[2]) || 1; return [v[0] / l, v[1] / l, v[2] / l]; };

/** Reoriented normal mapping of `detail` onto `base` (unit 3-vectors), as face.glsl's `rnm`. */
export function rnm(base, detail) {
  const t = [base[0], base[1], base[2] + 1];
  const u = [-detail[0], -detail[1], detail[2]];
  const d = (t[0] * u[0] + t[1] * u[1] + t[2] * u[2]) / t[2];
  return unit([t[0] * d - u[0], t[1] * d - u[1], t[2] * d - u[2]]);
}

/**
 * Eq. 7-8 for one pixel: the base normal and each wrinkle map's normal (unit 3-vectors) blended by
 * the coefficients; 'whiteout' (the paper's Eq. 8) or 'rnm'. Returns a unit 3-vector.
 */
export function blendNormals(base, maps, coefficients, method = 'whiteout') {
  if (method !== 'whiteout' && method !== 'rnm') throw new Error(`unknown blend ${JSON.stringify(method)}`);
  const etas = maps.map((m, k) => {
    const w = clip01(coefficients[k]);
    return [w * m[0], w * m[1], 1 + w * (m[2] - 1)]; // Eq. 7
  });
  if (method === 'whiteout') {
    const out = [base[0], base[1], base[2]];
    for (const e of etas) { out[0] += e[0]; out[1] += e[1]; out[2] *= e[2]; }
    return unit(out);
  }
  let out = unit(base);
  for (const e of etas) out = rnm(out, unit(e));
  return out;
}

/** Where a reference pose's region starts and where it is whole, as fractions of its largest
 * displacement (the Python library's MORPH_REGION). */
export const MORPH_REGION = [0.1, 0.25];

/** Each reference pose's displacement of one mesh, D_k = sum_u W_ku delta_u: `deltas` (U arrays
 * of V * 3), `reference` (K arrays of U weights from the neutral's); K arrays of V * 3. */
export function morphReference(deltas, reference) {
  const n = deltas.length ? deltas[0].length : 0;
  return reference.map((w) => {
    const d = new Float64Array(n);
    w.forEach((x, u) => { if (x) for (let i = 0; i < n; i++) d[i] += x * deltas[u][i]; });
    return d;
  });
}

/** The largest |D_vk| of an array of V * 3. */
export function largest(d) {
  let top = 0;
  for (let i = 0; i < d.length; i += 3) top = Math.max(top, Math.hypot(d[i], d[i + 1], d[i + 2]));
  return top;
}

/**
 * Eq. 4 for morph targets, its constant part, for one mesh (wrinkles.animate.MorphInfluence and
 * wrinkles.render.morphs): `deltas[u]` target u's displacement of every vertex (V * 3),
 * `reference[k][u]` pose k's weight of it from the neutral's, `tops[k]` the pose's largest
 * displacement over the whole character. Returns `pairs` ([k, u] of every target a pose uses and
 * that moves this mesh), `c` (pairs * V: c_kuv = delta_uv . D_vk / |D_vk|^2) and `region` (V * 4).
 */
export function morphTerm(deltas, reference, tops, region = MORPH_REGION) {
  const ref = morphReference(deltas, reference);
  const v = deltas.length ? deltas[0].length / 3 : 0;
  const [lo, hi] = region;
  const regions = new Float32Array(4 * v);
  const a = ref.map((d, k) => {
    const out = new Float64Array(3 * v);
    for (let i = 0; i < v; i++) {
      const x = d[3 * i], y = d[3 * i + 1], z = d[3 * i + 2];
      const len2 = x * x + y * y + z * z;
      const t = tops[k] > 0 ? clip01((Math.sqrt(len2) / tops[k] - lo) / (hi - lo)) : 0;
      const r = t * t * (3 - 2 * t);
      if (r <= 0) continue;
      regions[4 * i + k] = r;
      out[3 * i] = x / len2; out[3 * i + 1] = y / len2; out[3 * i + 2] = z / len2;
    }
    return out;
  });
  const pairs = [], rows = [];
  reference.forEach((w, k) => w.forEach((x, u) => {
    if (!x) return;
    const row = new Float32Array(v);
    let any = false;
    for (let i = 0; i < v; i++) {
      row[i] = deltas[u][3 * i] * a[k][3 * i] + deltas[u][3 * i + 1] * a[k][3 * i + 1] + deltas[u][3 * i + 2] * a[k][3 * i + 2];
      any = any || row[i] !== 0;
    }
    if (any) { pairs.push([k, u]); rows.push(row); }
  }));
  const c = new Float32Array(pairs.length * v);
  rows.forEach((row, s) => c.set(row, s * v));
  return { pairs, c, region: regions, vertices: v };
}

/** The morph term the vertex shader computes from morphTerm for the targets' weights now (from
 * the neutral's, `offsets[u]`): `curve(clamp(sum_u w_u c_kuv, 0, 1)) * r_vk`; (K, V). */
export function morphCoefficients(term, offsets, poses, curve = theta) {
  const v = term.vertices;
  const alpha = Array.from({ length: poses }, () => new Float64Array(v));
  term.pairs.forEach(([k, u], s) => {
    const w = offsets[u];
    if (w) for (let i = 0; i < v; i++) alpha[k][i] += w * term.c[s * v + i];
  });
  return alpha.map((row, k) => row.map((x, i) => curve(clip01(x)) * term.region[4 * i + k]));
}
