// parseExtras: what the plugin accepts of a glb's extras.wrinkles, and the one-line reasons it refuses.
import { test } from 'node:test';
import assert from 'node:assert/strict';

import { MAX_POSES, parseExtras } from '../src/index.js';

const json = { nodes: new Array(10).fill({}), images: new Array(6).fill({}) };
const good = () => ({
  version: 1,
  head_bone: { node: 2, name: 'head' },
  bone_position: 'origin',
  curve: 'theta',
  reference_poses: [{ name: 'brows_up', wrinkle_map: { image: 1 }, pose: { brow: { node: 4, translation: [0, 0.1, 0] } } }],
  expressions: { surprise: { pose: { brow: { node: 4, translation: [0, 0.05, 0] } }, animation: 0 } },
});

test('a well-formed extras block is read', () => {
  const spec = parseExtras(good(), json);
  assert.equal(spec.head, 2);
  assert.deepEqual(spec.referencePoses.map((r) => [r.name, r.image]), [['brows_up', 1]]);
  assert.deepEqual(Object.keys(spec.expressions), ['surprise']);
  assert.ok(Math.abs(spec.curve(0.5) - 0.5) < 1e-12);
});

test('a sampled curve table travels', () => {
  const e = good();
  e.curve = { x: [0, 1], y: [0, 0.5] };
  assert.equal(parseExtras(e, json).curve(1), 0.5);
});

for (const [what, change, words] of [
  ['another version', (e) => { e.version = 3; }, /version 3 is not 1 or 2/],
  ['a morph weight that is not a number', (e) => { e.version = 2; e.expressions.surprise.morphs = { jawOpen: 'wide' }; }, /morphs\["jawOpen"\] is not a number/],
  ['no head bone', (e) => { delete e.head_bone; }, /head_bone/],
  ['a head bone past the nodes', (e) => { e.head_bone.node = 10; }, /head_bone/],
  ['an unknown bone position', (e) => { e.bone_position = 'middle'; }, /bone_position/],
  ['an unknown curve', (e) => { e.curve = 'wobble'; }, /unknown curve/],
  ['no reference pose', (e) => { e.reference_poses = []; }, /reference_poses/],
  ['too many reference poses', (e) => { e.reference_poses = new Array(MAX_POSES + 1).fill(e.reference_poses[0]); }, /the shader holds 4/],
  ['a wrinkle map past the images', (e) => { e.reference_poses[0].wrinkle_map.image = 6; }, /wrinkle_map has no valid image index/],
  ['a pose of a node past the nodes', (e) => { e.reference_poses[0].pose.brow.node = 99; }, /no valid node index/],
  ['a rotation of three numbers', (e) => { e.expressions.surprise.pose.brow.rotation = [0, 0, 1]; }, /rotation is not 4 numbers/],
  ['expressions as a list', (e) => { e.expressions = []; }, /expressions is not an object/],
]) {
  test(`refused: ${what}`, () => {
    const e = good();
    change(e);
    assert.throws(() => parseExtras(e, json), words);
  });
}

test('version 2 carries morph weights by name, for reference poses and expressions', () => {
  const e = good();
  e.version = 2;
  e.reference_poses[0].morphs = { jawOpen: 1 };
  e.expressions.surprise.morphs = { jawOpen: 0.5, browInnerUp_L: 0.25 };
  const spec = parseExtras(e, json);
  assert.deepEqual(spec.referencePoses[0].morphs, { jawOpen: 1 });
  assert.deepEqual(spec.expressions.surprise.morphs, { jawOpen: 0.5, browInnerUp_L: 0.25 });
  assert.deepEqual(parseExtras(good(), json).expressions.surprise.morphs, {});
});

test('a reference pose may carry its own curve', () => {
  const e = good();
  e.reference_poses[0].curve = { x: [0, 1], y: [0, 0.25] };
  const spec = parseExtras(e, json);
  assert.equal(spec.referencePoses[0].curve(1), 0.25);
  assert.ok(Math.abs(parseExtras(good(), json).referencePoses[0].curve(0.5) - 0.5) < 1e-12);
  e.reference_poses[0].curve = 'wobbly';
  assert.throws(() => parseExtras(e, json), /unknown curve/);
});
