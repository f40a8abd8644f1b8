// The module's maths (Eq. 4-8) against the Python library's, on fixtures it exports:
//   WRINKLES_FIXTURES=fixtures.json node --test js/test/
// (tests/test_js.py writes the fixtures and runs this; without them, only the self-contained cases run.)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

import {
  BoneInfluence, CURVES, blendNormals, boneInfluence, invertAffine, makeCurve, morphCoefficients, morphTerm,
  positionsInHead, theta, vertexCoefficients,
} from '../src/maths.js';

const TOL = 1e-5;
const close = (a, b, what) => {
  assert.equal(a.length, b.length, `${what}: lengths`);
  for (let i = 0; i < a.length; i++) assert.ok(Math.abs(a[i] - b[i]) <= TOL, `${what}[${i}]: ${a[i]} against ${b[i]}`);
};
const fixtures = process.env.WRINKLES_FIXTURES ? JSON.parse(readFileSync(process.env.WRINKLES_FIXTURES, 'utf8')) : null;

test('Eq. 6 is 0 at 0, 1 at 1, a half at a half, flat at both ends and clamped', () => {
  assert.equal(theta(0), 0);
  assert.ok(Math.abs(theta(1) - 1) < 1e-15 && Math.abs(theta(0.5) - 0.5) < 1e-15);
  assert.equal(theta(-3), 0);
  assert.ok(Math.abs(theta(7) - 1) < 1e-15);
  assert.ok(theta(0.01) < 0.001 && theta(0.99) > 0.999);
});

test('a curve table interpolates linearly and refuses what is not one', () => {
  const c = makeCurve({ x: [0, 0.5, 1], y: [0, 0.8, 1] });
  assert.ok(Math.abs(c(0.25) - 0.4) < 1e-12 && Math.abs(c(0.75) - 0.9) < 1e-12 && c(2) === 1);
  assert.throws(() => makeCurve({ x: [0, 0], y: [0, 1] }), /increase/);
  assert.throws(() => makeCurve('wobbly'), /unknown curve/);
});

test('a bone that moves halfway to its reference position has alpha 0.5; one that does not move, 0', () => {
  const alpha = boneInfluence([0, 0, 0, 1, 1, 1], [0.5, 0, 0, 1, 1, 1], [[1, 0, 0, 1, 1, 1]]);
  assert.deepEqual(Array.from(alpha[0]), [0.5, 0]);
});

test('the inverse of an affine matrix undoes it', () => {
  const m = [0, 2, 0, 0, -2, 0, 0, 0, 0, 0, 2, 0, 1, 2, 3, 1]; // a rotation about z, scale 2, a shift
  const inv = invertAffine(m);
  const p = [0.3, -0.7, 1.1];
  const q = [m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12], m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13], m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14]];
  const back = [inv[0] * q[0] + inv[4] * q[1] + inv[8] * q[2] + inv[12], inv[1] * q[0] + inv[5] * q[1] + inv[9] * q[2] + inv[13], inv[2] * q[0] + inv[6] * q[1] + inv[10] * q[2] + inv[14]];
  close(back, p, 'inverse');
});

test('the Python library\'s bone positions in the head frame (Eq. 4\'s P_j)', { skip: !fixtures }, () => {
  for (const c of fixtures.positions) close(positionsInHead(c.worlds, c.head_world, c.mode, c.tails), c.expected, `positions ${c.name}`);
});

test('the Python library\'s Eq. 4 on a real rig', { skip: !fixtures }, () => {
  for (const c of fixtures.alpha) {
    const bi = new BoneInfluence(c.neutral, c.reference);
    c.expected.forEach((row, k) => close(bi.alpha(c.current)[k], row, `alpha ${c.name} pose ${k}`));
  }
});

test('the Python library\'s Eq. 5 and its curves', { skip: !fixtures }, () => {
  for (const c of fixtures.coefficients) {
    const beta = vertexCoefficients(c.alpha, c.joints, c.weights, c.mode, makeCurve(c.curve));
    c.expected.forEach((row, k) => close(beta[k], row, `beta ${c.name} ${c.mode} ${JSON.stringify(c.curve)} pose ${k}`));
  }
  for (const c of fixtures.curves) close(c.x.map(makeCurve(c.curve)), c.expected, `curve ${JSON.stringify(c.curve)}`);
});

test('the Python library\'s Eq. 7-8, whiteout and RNM', { skip: !fixtures }, () => {
  for (const c of fixtures.blend) {
    c.base.forEach((b, i) => {
      const maps = c.maps.map((m) => m[i]);
      const w = c.coefficients.map((cf) => cf[i]);
      close(blendNormals(b, maps, w, c.method), c.expected[i], `blend ${c.method} pixel ${i}`);
    });
  }
});

test('every named curve is the Python library\'s', { skip: !fixtures }, () => {
  assert.deepEqual(Object.keys(CURVES).sort(), [...fixtures.curve_names].sort());
});

test('Eq. 4 for morphs: 1 at the reference pose, a half halfway, nothing outside the region or from another pose\'s target', () => {
  const moved = new Float64Array([0, 0.01, 0, 0, 0.0001, 0, 0.004, 0, 0]);
  const deltas = [moved, moved.slice()];   // target 1 moves the mesh as target 0 does
  const term = morphTerm(deltas, [[1, 0]], [0.01]);
  const at = morphCoefficients(term, [1, 0], 1, (x) => x)[0];
  assert.ok(Math.abs(at[0] - 1) < 1e-6 && at[1] === 0 && Math.abs(at[2] - 1) < 1e-6);
  assert.ok(Math.abs(morphCoefficients(term, [0.5, 0], 1, (x) => x)[0][0] - 0.5) < 1e-6);
  assert.ok(morphCoefficients(term, [-1, 0], 1)[0].every((b) => b === 0));
  assert.ok(morphCoefficients(term, [0, 1], 1)[0].every((b) => b === 0));   // pose 0 does not use target 1
});

test('the morph term is the Python library\'s', { skip: !fixtures }, () => {
  assert.ok(fixtures.morphs.length >= 2);
  for (const f of fixtures.morphs) {
    const term = morphTerm(f.deltas.map((d) => Float64Array.from(d)), f.reference, f.tops);
    assert.deepEqual(term.pairs, f.pairs, `${f.name} pairs`);
    close(term.c, f.c, `${f.name} c`);
    close(term.region, f.region, `${f.name} region`);
    const got = morphCoefficients(term, f.offsets, f.reference.length, theta);
    got.forEach((row, k) => close(row, f.expected[k], `${f.name} pose ${k}`));
  }
});
