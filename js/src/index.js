// wrinkles-three: a GLTFLoader plugin that plays the wrinkles of a glb `wrinkles export` writes.
//
//   const loader = new GLTFLoader();
//   loader.register((parser) => new WrinklesPlugin(parser));
//   const gltf = await loader.loadAsync('face-wrinkles.glb');
//   const wrinkles = gltf.userData.wrinkles;   // undefined when the glb has no extras.wrinkles
//   wrinkles.setExpression('smile', 1.0);
//   // each frame, after an AnimationMixer or your own bone edits:
//   wrinkles.update();
//
// The plugin reads the glb's `extras.wrinkles` (the schema of docs/guide/export.md), takes the
// wrinkle maps from its images and upgrades the skinned meshes' MeshStandardMaterial or
// MeshPhysicalMaterial in place: Eq. 5 in the vertex shader from the skin's indices and weights,
// Eq. 7-8 (or reoriented normal mapping) in three.js's own normal-map chunk, so that its lights,
// shadows, tone mapping and colour management stay as they are. Eq. 4 and the curve (Eq. 6, or the
// glb's table) run on the CPU in update(), once a frame, per joint.

import {
  BufferAttribute, DataTexture, FloatType, LinearFilter, LinearMipmapNearestFilter, NearestFilter, NoColorSpace, Quaternion,
  RGBAFormat, RepeatWrapping, SRGBColorSpace, Vector3,
} from 'three';

import { BoneInfluence, largest, makeCurve, morphReference, morphTerm, positionsInHead } from './maths.js';

export {
  BoneInfluence, CURVES, MORPH_REGION, blendNormals, boneInfluence, makeCurve, morphCoefficients, morphTerm, theta,
  vertexCoefficients,
} from './maths.js';

const MORPH_WIDTH = 4096;   // texels a row of the coefficient texture, as the desktop renderer's

export const MAX_POSES = 4;
export const VIEWS = ['shaded', 'influence'];
export const BLENDS = ['whiteout', 'rnm'];
export const MODES = ['paper', 'weighted'];

/** The GLTFLoader plugin: `loader.register((parser) => new WrinklesPlugin(parser))`. */
export class WrinklesPlugin {
  constructor(parser, options = {}) {
    this.parser = parser;
    this.name = 'wrinkles_extras';
    this.options = options;
  }

  async afterRoot(gltf) {
    const json = this.parser.json;
    const extras = json.extras && typeof json.extras === 'object' ? json.extras.wrinkles : undefined;
    if (gltf.userData) delete gltf.userData.wrinkles; // (GLTFLoader copies the raw extras there)
    if (extras === undefined) return;
    try {
      const spec = parseExtras(extras, json);
      gltf.userData.wrinkles = await WrinklesController.build(gltf, this.parser, spec, this.options);
    } catch (e) {
      console.warn(`wrinkles-three: ${e.message}; the scene loads without wrinkles`);
    }
  }
}

const isIndex = (v, n) => Number.isInteger(v) && v >= 0 && v < n;
const isVec = (v, n) => Array.isArray(v) && v.length === n && v.every((x) => typeof x === 'number' && Number.isFinite(x));

function parsePose(obj, where, json) {
  const nodes = (json.nodes || []).length;
  if (obj === undefined) return [];
  if (!obj || typeof obj !== 'object' || Array.isArray(obj)) throw new Error(`extras.wrinkles: ${where}.pose is not an object`);
  return Object.entries(obj).map(([name, t]) => {
    if (!t || typeof t !== 'object' || !isIndex(t.node, nodes)) throw new Error(`extras.wrinkles: ${where}.pose[${JSON.stringify(name)}] has no valid node index`);
    for (const [key, n] of [['translation', 3], ['rotation', 4], ['scale', 3]]) {
      if (t[key] !== undefined && !isVec(t[key], n)) throw new Error(`extras.wrinkles: ${where}.pose[${JSON.stringify(name)}].${key} is not ${n} numbers`);
    }
    return { node: t.node, translation: t.translation, rotation: t.rotation, scale: t.scale };
  });
}

function parseMorphs(obj, where) {
  if (obj === undefined) return {};
  if (!obj || typeof obj !== 'object' || Array.isArray(obj)) throw new Error(`extras.wrinkles: ${where}.morphs is not an object`);
  for (const [name, w] of Object.entries(obj)) {
    if (typeof w !== 'number' || !Number.isFinite(w)) throw new Error(`extras.wrinkles: ${where}.morphs[${JSON.stringify(name)}] is not a number`);
  }
  return { ...obj };
}

/** The checked content of `extras.wrinkles` (version 2, or 1 without morphs); throws an Error naming the problem. */
export function parseExtras(extras, json) {
  if (!extras || typeof extras !== 'object') throw new Error('extras.wrinkles is not an object');
  if (extras.version !== 1 && extras.version !== 2) throw new Error(`extras.wrinkles: version ${JSON.stringify(extras.version)} is not 1 or 2`);
  const nodes = (json.nodes || []).length, images = (json.images || []).length;
  const head = extras.head_bone;
  if (!head || !isIndex(head.node, nodes)) throw new Error('extras.wrinkles: head_bone has no valid node index');
  const bonePosition = extras.bone_position === undefined ? 'origin' : extras.bone_position;
  if (bonePosition !== 'origin' && bonePosition !== 'tail') throw new Error(`extras.wrinkles: unknown bone_position ${JSON.stringify(bonePosition)}`);
  const curve = makeCurve(extras.curve === undefined ? 'theta' : extras.curve);
  const refs = extras.reference_poses;
  if (!Array.isArray(refs) || refs.length < 1) throw new Error('extras.wrinkles: reference_poses is not a list of at least one pose');
  if (refs.length > MAX_POSES) throw new Error(`extras.wrinkles: ${refs.length} reference poses; the shader holds ${MAX_POSES}`);
  const referencePoses = refs.map((r, k) => {
    const where = `reference_poses[${k}]`;
    if (!r || typeof r !== 'object' || typeof r.name !== 'string') throw new Error(`extras.wrinkles: ${where} has no name`);
    if (!r.wrinkle_map || !isIndex(r.wrinkle_map.image, images)) throw new Error(`extras.wrinkles: ${where}.wrinkle_map has no valid image index`);
    const own = r.curve === undefined ? curve : makeCurve(r.curve);   // a pose's own curve, else the glb's
    return { name: r.name, image: r.wrinkle_map.image, pose: parsePose(r.pose, where, json), morphs: parseMorphs(r.morphs, where), curve: own };
  });
  const exprs = extras.expressions === undefined ? {} : extras.expressions;
  if (!exprs || typeof exprs !== 'object' || Array.isArray(exprs)) throw new Error('extras.wrinkles: expressions is not an object');
  const expressions = {};
  for (const [name, e] of Object.entries(exprs)) {
    if (!e || typeof e !== 'object') throw new Error(`extras.wrinkles: expressions[${JSON.stringify(name)}] is not an object`);
    const where = `expressions[${JSON.stringify(name)}]`;
    expressions[name] = { pose: parsePose(e.pose, where, json), morphs: parseMorphs(e.morphs, where) };
  }
  return { head: head.node, bonePosition, curve, referencePoses, expressions };
}

// ---- shader chunks ------------------------------------------------------------------------------

const VERTEX_PARS = /* glsl */ `
uniform highp sampler2D wrinklesCurved;   // per joint of the skeleton: curve(alpha) of poses 1..4
uniform int wrinklesMode;                 // 0 the paper's Eq. 5 (lambda 1), 1 weighted
varying vec4 vWrinklesBeta;
varying vec2 vWrinklesUv;                 // TEXCOORD_0 as it is: the wrinkle maps' UV space
`;

// Eq. 4 for morph targets (wrinkles.animate.MorphInfluence): each vertex its own bone, each
// reference pose counting its own targets. update() lists the weights three.js holds now, whoever
// set them (an expression, an animation, a face tracker).
const MORPH_PARS = /* glsl */ `
#define WRINKLES_MORPHS 1
attribute vec4 wrinklesMorphRegion;   // r_vk of each reference pose
uniform highp sampler2D wrinklesMorphCoef;   // c_kuv of slot s = (k, u) at texel s * V + v (red)
uniform highp sampler2D wrinklesMorphList;   // the frame's (slot, weight, k) of the used targets' weights
uniform int wrinklesMorphCount;
uniform int wrinklesMorphVertices;
uniform highp sampler2D wrinklesCurveTable;   // 256 x 4: row k pose k's curve at x = i / 255 (red)
float wrinklesCurve( float a, int k ) {   // pose k's table
	float x = clamp( a, 0.0, 1.0 ) * 255.0;
	int i = min( int( x ), 254 );
	return mix( texelFetch( wrinklesCurveTable, ivec2( i, k ), 0 ).r, texelFetch( wrinklesCurveTable, ivec2( i + 1, k ), 0 ).r, x - float( i ) );
}
`;

const VERTEX_MAIN = /* glsl */ `
	// Eq. 5: beta_k = clamp(sum over the vertex's joints of lambda * curve(alpha_kj), 0, 1)
	vec4 wrinklesBeta = vec4( 0.0 );
#ifdef USE_SKINNING
	for ( int s = 0; s < 4; s ++ ) {
		float w = skinWeight[ s ];
		if ( w <= 0.0 ) continue;
		int j = int( skinIndex[ s ] + 0.5 );
		bool repeated = false;
		for ( int t = 0; t < s; t ++ ) {
			if ( int( skinIndex[ t ] + 0.5 ) == j && skinWeight[ t ] > 0.0 ) repeated = true;
		}
		float lambda = wrinklesMode == 0 ? ( repeated ? 0.0 : 1.0 ) : w;
		wrinklesBeta += lambda * texelFetch( wrinklesCurved, ivec2( j, 0 ), 0 );
	}
#endif
	vWrinklesBeta = clamp( wrinklesBeta, 0.0, 1.0 );
#ifdef WRINKLES_MORPHS
	{   // the larger of the bones' term and the morphs' (wrinkles.animate.combine)
		vec4 am = vec4( 0.0 );
		for ( int i = 0; i < wrinklesMorphCount; i ++ ) {
			vec4 e = texelFetch( wrinklesMorphList, ivec2( i, 0 ), 0 );
			int t = int( e.x ) * wrinklesMorphVertices + gl_VertexID;
			am[ int( e.z ) ] += e.y * texelFetch( wrinklesMorphCoef, ivec2( t % ${MORPH_WIDTH}, t / ${MORPH_WIDTH} ), 0 ).r;
		}
		am = clamp( am, 0.0, 1.0 );
		vec4 curved = vec4( wrinklesCurve( am.x, 0 ), wrinklesCurve( am.y, 1 ), wrinklesCurve( am.z, 2 ), wrinklesCurve( am.w, 3 ) );
		vWrinklesBeta = max( vWrinklesBeta, curved * wrinklesMorphRegion );
	}
#endif
	vWrinklesUv = uv;
`;

function fragmentPars(poses) {
  const maps = Array.from({ length: Math.ceil(poses / 2) }, (_, k) => `uniform sampler2D wrinklesMaps${k};   // poses ${2 * k + 1} and ${2 * k + 2}: x, y of each`).join('\n');
  return /* glsl */ `
${maps}
uniform float wrinklesEnabled;
uniform int wrinklesView;      // 0 shaded, 1 influence
varying vec4 vWrinklesBeta;
varying vec2 vWrinklesUv;
vec3 wrinklesEta( vec2 rg, float w ) {
	vec2 xy = rg * 2.0 - 1.0;
	vec3 n = vec3( xy, sqrt( max( 1.0 - dot( xy, xy ), 0.0 ) ) );
	return vec3( 0.0, 0.0, 1.0 ) + w * ( n - vec3( 0.0, 0.0, 1.0 ) );   // Eq. 7
}
vec3 wrinklesRnm( vec3 base, vec3 detail ) {
	vec3 t = base + vec3( 0.0, 0.0, 1.0 );
	vec3 u = detail * vec3( - 1.0, - 1.0, 1.0 );
	return normalize( t * dot( t, u ) / t.z - u );
}
`;
}

function fragmentNormal(poses, blend) {
  const steps = Array.from({ length: poses }, (_, k) => {
    const w = ['x', 'y', 'z', 'w'][k];
    const fetch = k % 2 === 0 ? `\t\tvec4 wt${k >> 1} = texture2D( wrinklesMaps${k >> 1}, vWrinklesUv );\n` : '';
    const eta = `wrinklesEta( wt${k >> 1}.${k % 2 === 0 ? 'rg' : 'ba'}, vWrinklesBeta.${w} )`;
    return fetch + (blend === 'rnm'
      ? `\t\tmapN = wrinklesRnm( normalize( mapN ), normalize( ${eta} ) );`
      : `\t\t{ vec3 e = ${eta}; mapN = vec3( mapN.xy + e.xy, mapN.z * e.z ); }   // Eq. 8`);
  }).join('\n');
  return /* glsl */ `
#if defined( USE_NORMALMAP_TANGENTSPACE )
	vec3 mapN = texture2D( normalMap, vNormalMapUv ).xyz * 2.0 - 1.0;
	mapN.xy *= abs( normalScale );   // the material's scale, on its own map only
	if ( wrinklesEnabled > 0.5 ) {
${steps}
	}
	mapN = normalize( mapN );
	mapN.xy *= sign( normalScale ) + vec2( equal( normalScale, vec2( 0.0 ) ) );   // three.js's tangent frame (derivative tangents flip y)
	normal = normalize( tbn * mapN );
#else
#include <normal_fragment_maps>
#endif
`;
}

const FRAGMENT_INFLUENCE = /* glsl */ `
	if ( wrinklesView == 1 ) {   // reference pose 1 red, 2 green, as the paper's figures
		vec4 b = vWrinklesBeta;
		diffuseColor.rgb = vec3( 0.55 ) * ( 1.0 - min( b.x + b.y, 1.0 ) ) + vec3( b.x, b.y, 0.0 );
	}
`;

/** The wrinkle maps two to a texture (x and y of each; z is rebuilt from the unit length), as the
 * desktop renderer packs them: one fetch for two poses. The first map's size; RGBA8, mipmapped. */
function packPairs(images) {
  const w = images[0].width, h = images[0].height;
  const canvas = typeof OffscreenCanvas !== 'undefined' ? new OffscreenCanvas(w, h) : Object.assign(document.createElement('canvas'), { width: w, height: h });
  const ctx = canvas.getContext('2d', { willReadFrequently: true });
  const pixels = images.map((img) => { ctx.clearRect(0, 0, w, h); ctx.drawImage(img, 0, 0, w, h); return ctx.getImageData(0, 0, w, h).data; });
  const out = [];
  for (let k = 0; k < pixels.length; k += 2) {
    const data = new Uint8Array(4 * w * h).fill(128);
    const a = pixels[k], b = pixels[k + 1];
    for (let i = 0; i < w * h; i++) {
      data[4 * i] = a[4 * i]; data[4 * i + 1] = a[4 * i + 1];
      if (b) { data[4 * i + 2] = b[4 * i]; data[4 * i + 3] = b[4 * i + 1]; }
    }
    const t = new DataTexture(data, w, h, RGBAFormat);
    t.colorSpace = NoColorSpace;
    t.generateMipmaps = true;
    t.minFilter = LinearMipmapNearestFilter; // (bilinear within the nearest level: half the texel reads of trilinear)
    t.magFilter = LinearFilter;
    t.wrapS = t.wrapT = RepeatWrapping;
    t.needsUpdate = true;
    out.push(t);
  }
  return out;
}

/**
 * Textures of 4x4 texels or less are placeholders (Rocketbox's glb carries 1x1 ones): draw them as a
 * neutral skin (`skin`, sRGB) and a flat normal map, as `wrinkles render` does; with `untextured`
 * (a glb with no real texture, a bare scanned head), plain white materials too. Returns how many it
 * replaced. The plugin never calls this: a page that wants it does.
 */
export function replacePlaceholderTextures(root, skin = [0.80, 0.64, 0.56], { untextured = false } = {}) {
  const small = (t) => t && t.image && Math.max(t.image.width || 0, t.image.height || 0) <= 4;
  const white = (m) => !m.map && m.color && m.color.r === 1 && m.color.g === 1 && m.color.b === 1;
  const flat = flatNormalMap();
  let replaced = 0;
  root.traverse((o) => {
    for (const m of (o.isMesh ? [].concat(o.material) : [])) {
      if (small(m.map) || (untextured && white(m))) { m.map = null; m.color.setRGB(skin[0], skin[1], skin[2], SRGBColorSpace); m.needsUpdate = true; replaced++; }
      if (small(m.normalMap)) { m.normalMap = flat; replaced++; }
    }
  });
  return replaced;
}

/** A float RGBA texture read with texelFetch. */
function floatTexture(data, w, h) {
  const t = new DataTexture(data, w, h, RGBAFormat, FloatType);
  t.minFilter = t.magFilter = NearestFilter;
  t.needsUpdate = true;
  return t;
}

/** Each pose's curve sampled at x = i / 255, row k pose k's, as the desktop renderer bakes them (the morph term's tables). */
function curveTable(curves) {
  const data = new Float32Array(4 * 256 * MAX_POSES);
  for (let k = 0; k < MAX_POSES; k++) {
    const f = curves[Math.min(k, curves.length - 1)];
    for (let i = 0; i < 256; i++) data[4 * (256 * k + i)] = f(i / 255);
  }
  return floatTexture(data, 256, MAX_POSES);
}

function flatNormalMap() {
  const t = new DataTexture(new Uint8Array([128, 128, 255, 255]), 1, 1, RGBAFormat);
  t.colorSpace = NoColorSpace;
  t.needsUpdate = true;
  return t;
}

// ---- the controller ------------------------------------------------------------------------------

/** What `gltf.userData.wrinkles` holds: the wrinkles of one loaded glb. */
export class WrinklesController {
  constructor() {
    this._enabled = { value: 1 };
    this._view = { value: 0 };
    this._mode = { value: 0 };
    this._blend = 'whiteout';
    this._materials = [];
  }

  /** Build the controller of a loaded glb (the plugin calls this). */
  static async build(gltf, parser, spec, options = {}) {
    const c = new WrinklesController();
    c.root = gltf.scene;
    c.curve = spec.curve;
    c.curves = spec.referencePoses.map((r) => r.curve || spec.curve);   // each reference pose's
    c.referencePoses = spec.referencePoses.map((r) => r.name);
    c.expressions = Object.keys(spec.expressions);
    c._expressionPoses = spec.expressions;
    const nodes = await parser.getDependencies('node');
    c._nodes = nodes;
    c._head = nodes[spec.head];
    c._rest = nodes.map((n) => n && { position: n.position.clone(), quaternion: n.quaternion.clone(), scale: n.scale.clone() });
    // the joints of every skinned mesh, by node index; the meshes with morph targets
    const meshes = [], morphed = [];
    gltf.scene.traverse((o) => {
      if (o.isSkinnedMesh) meshes.push(o);
      if (o.isMesh && o.morphTargetDictionary && o.geometry.morphAttributes.position) morphed.push(o);
    });
    if (!meshes.length && !morphed.length) throw new Error('no skinned mesh and no morph targets to wrinkle');
    const nodeOf = (bone) => {
      const a = parser.associations.get(bone);
      if (!a || a.nodes === undefined) throw new Error(`bone ${bone.name} is not a glTF node`);
      return a.nodes;
    };
    const jointNodes = [...new Set(meshes.flatMap((m) => m.skeleton.bones.map(nodeOf)))].sort((a, b) => a - b);
    c._jointNodes = jointNodes;
    const slot = new Map(jointNodes.map((n, i) => [n, i]));
    c._mode_bone = spec.bonePosition;
    c._tails = spec.bonePosition === 'tail' ? tailOffsets(jointNodes.map((i) => nodes[i]), nodes) : null;
    // Eq. 4's constant part: the joints at rest and in each reference pose
    const neutral = c._positions();
    const reference = spec.referencePoses.map((r) => { c._restAll(); c._apply(r.pose, 1); return c._positions(); });
    c._morphMeshes = morphed.map((mesh) => ({ mesh, geometry: mesh.geometry, rest: Array.from(mesh.morphTargetInfluences) }));
    c._restAll();
    c._influence = new BoneInfluence(neutral, reference);
    c._morphs = spec.referencePoses.some((r) => Object.keys(r.morphs).length > 0) && morphed.length > 0;
    if (c._morphs) c._morphTerms(spec.referencePoses);
    c.alpha = reference.map(() => new Float64Array(jointNodes.length));
    // the wrinkle maps, as the glb's own textures are read
    const maps = await Promise.all(spec.referencePoses.map((r) => parser.loadImageSource(r.image, parser.textureLoader)));
    c._poses = maps.length;
    c._maps = packPairs(maps.map((t) => t.image));
    // per skeleton: the joints' curve(alpha) as a float texture the vertex shader fetches
    c._skeletons = new Map();
    c._curveTable = curveTable(c.curves);
    const upgraded = new Set();
    for (const mesh of meshes) {
      if (!c._skeletons.has(mesh.skeleton)) {
        const bones = mesh.skeleton.bones;
        const data = new Float32Array(4 * bones.length);
        const tex = new DataTexture(data, bones.length, 1, RGBAFormat, FloatType);
        tex.needsUpdate = true;
        c._skeletons.set(mesh.skeleton, { tex, data, slots: bones.map((b) => slot.get(nodeOf(b))) });
      }
      c._upgrade(mesh, options);
      upgraded.add(mesh);
    }
    for (const { mesh } of c._morphMeshes) if (!upgraded.has(mesh)) c._upgrade(mesh, options);
    c.update();
    return c;
  }

  /** Eq. 4 for morphs, its constant part: every morph mesh's coefficient texture and region
   * attribute (maths.js morphTerm), and the list the frame's weights go in. */
  _morphTerms(refs) {
    const per = this._morphMeshes.map((entry) => {
      const { mesh, rest } = entry;
      const targets = mesh.geometry.morphAttributes.position, dict = mesh.morphTargetDictionary;
      const n = mesh.geometry.attributes.position.count;
      const deltas = targets.map((t) => {
        const d = new Float64Array(3 * n);
        for (let i = 0; i < n; i++) { d[3 * i] = t.getX(i); d[3 * i + 1] = t.getY(i); d[3 * i + 2] = t.getZ(i); }
        return d;
      });
      const reference = refs.map((r) => {
        const w = rest.map(() => 0);
        for (const [name, value] of Object.entries(r.morphs)) if (name in dict) w[dict[name]] = value - rest[dict[name]];
        return w;
      });
      return { entry, deltas, reference };
    });
    const tops = refs.map((_, k) => Math.max(0, ...per.map(({ deltas, reference }) => largest(morphReference(deltas, [reference[k]])[0]))));
    for (const { entry, deltas, reference } of per) {
      const term = morphTerm(deltas, reference, tops);
      entry.geometry.setAttribute('wrinklesMorphRegion', new BufferAttribute(term.region, 4));
      const rows = Math.max(1, Math.ceil(term.c.length / MORPH_WIDTH));
      const data = new Float32Array(4 * rows * MORPH_WIDTH);
      term.c.forEach((x, i) => { data[4 * i] = x; });
      entry.coef = floatTexture(data, MORPH_WIDTH, rows);
      entry.list = floatTexture(new Float32Array(4 * Math.max(1, term.pairs.length)), Math.max(1, term.pairs.length), 1);
      entry.term = term;
      entry.uniforms = {
        wrinklesMorphCoef: { value: entry.coef }, wrinklesMorphList: { value: entry.list },
        wrinklesMorphCount: { value: 0 }, wrinklesMorphVertices: { value: term.vertices },
      };
    }
  }

  /** The frame's (slot, weight, k) of every morph mesh: the used targets' weights now, from rest. */
  _updateMorphs() {
    for (const e of this._morphMeshes) {
      if (!e.term) continue;
      const data = e.list.image.data;
      let n = 0;
      e.term.pairs.forEach(([k, u], s) => {
        const w = e.mesh.morphTargetInfluences[u] - e.rest[u];
        if (w) { data.set([s, w, k, 0], 4 * n); n++; }
      });
      e.uniforms.wrinklesMorphCount.value = n;
      e.list.needsUpdate = true;
    }
  }

  /** Wrinkles on (true) or off: the same frame without them. */
  get enabled() { return this._enabled.value > 0.5; }
  set enabled(on) { this._enabled.value = on ? 1 : 0; }

  /** 'shaded' or 'influence' (each vertex's coefficient: reference pose 1 red, 2 green). */
  get view() { return VIEWS[this._view.value]; }
  set view(name) {
    if (!VIEWS.includes(name)) throw new Error(`unknown view ${JSON.stringify(name)} (use one of: ${VIEWS.join(', ')})`);
    this._view.value = VIEWS.indexOf(name);
  }

  /** Eq. 5's sum: 'paper' (every joint of the vertex counts 1) or 'weighted' (by its skin weight). */
  get mode() { return MODES[this._mode.value]; }
  set mode(name) {
    if (!MODES.includes(name)) throw new Error(`unknown mode ${JSON.stringify(name)} (use one of: ${MODES.join(', ')})`);
    this._mode.value = MODES.indexOf(name);
  }

  /** Eq. 8's 'whiteout' (the paper's) or 'rnm' (reoriented normal mapping); recompiles the materials. */
  get blend() { return this._blend; }
  set blend(name) {
    if (!BLENDS.includes(name)) throw new Error(`unknown blend ${JSON.stringify(name)} (use one of: ${BLENDS.join(', ')})`);
    this._blend = name;
    for (const m of this._materials) m.needsUpdate = true;
  }

  /** Pose the skeleton and the morph targets as expression `name`, a fraction `amount` of the way from rest (0: rest). */
  setExpression(name, amount = 1) {
    if (!(name in this._expressionPoses)) throw new Error(`unknown expression ${JSON.stringify(name)} (the glb has: ${this.expressions.join(', ')})`);
    this._restAll();
    const t = Math.min(Math.max(amount, 0), 1);
    this._apply(this._expressionPoses[name].pose, t);
    this._applyMorphs(this._expressionPoses[name].morphs, t);
    this.update();
  }

  /** Add `t` times an expression's morph weights (their offsets from rest) to the meshes' influences. */
  _applyMorphs(morphs, t) {
    for (const { mesh, rest } of this._morphMeshes) {
      for (const [name, w] of Object.entries(morphs)) {
        const i = mesh.morphTargetDictionary[name];
        if (i !== undefined) mesh.morphTargetInfluences[i] += t * (w - rest[i]);
      }
    }
  }

  /**
   * Pose the skeleton as several expressions mixed: `{name: strength}`, each strength 0 to 1, the
   * bones' offsets from rest added (rotations as normalised sums). Unknown names throw.
   */
  setExpressions(strengths) {
    for (const name of Object.keys(strengths)) {
      if (!(name in this._expressionPoses)) throw new Error(`unknown expression ${JSON.stringify(name)} (the glb has: ${this.expressions.join(', ')})`);
    }
    this._restAll();
    const sums = new Map(); // node -> {t, q, s}
    for (const [name, w0] of Object.entries(strengths)) {
      const w = Math.min(Math.max(Number(w0) || 0, 0), 1);
      if (w <= 0) continue;
      this._applyMorphs(this._expressionPoses[name].morphs, w);
      for (const p of this._expressionPoses[name].pose) {
        const r = this._rest[p.node];
        if (!r) continue;
        if (!sums.has(p.node)) sums.set(p.node, { t: r.position.clone(), q: r.quaternion.toArray(), s: r.scale.clone() });
        const acc = sums.get(p.node);
        if (p.translation) acc.t.addScaledVector(new Vector3().fromArray(p.translation).sub(r.position), w);
        if (p.scale) acc.s.addScaledVector(new Vector3().fromArray(p.scale).sub(r.scale), w);
        if (p.rotation) {
          const q0 = r.quaternion.toArray();
          const sign = p.rotation.reduce((d, v, i) => d + v * q0[i], 0) < 0 ? -1 : 1;
          for (let i = 0; i < 4; i++) acc.q[i] += w * (sign * p.rotation[i] - q0[i]);
        }
      }
    }
    for (const [node, acc] of sums) {
      const n = this._nodes[node];
      n.position.copy(acc.t);
      n.scale.copy(acc.s);
      n.quaternion.fromArray(acc.q).normalize();
    }
    this.update();
  }

  /** Eq. 4 from the bones as they are now, in the head bone's frame; call it once a frame. */
  update() {
    if (this._morphs) this._updateMorphs();
    this.alpha = this._influence.alpha(this._positions());
    const curved = this.alpha.map((a, k) => Float64Array.from(a, this.curves[k]));
    for (const { tex, data, slots } of this._skeletons.values()) {
      data.fill(0);
      slots.forEach((s, i) => { for (let k = 0; k < curved.length; k++) data[4 * i + k] = curved[k][s]; });
      tex.needsUpdate = true;
    }
  }

  _positions() {
    this.root.updateMatrixWorld(true);
    const worlds = new Float64Array(16 * this._jointNodes.length);
    this._jointNodes.forEach((n, i) => worlds.set(this._nodes[n].matrixWorld.elements, 16 * i));
    return positionsInHead(worlds, this._head.matrixWorld.elements, this._mode_bone, this._tails);
  }

  _restAll() {
    this._nodes.forEach((n, i) => {
      const r = this._rest[i];
      if (n && r) { n.position.copy(r.position); n.quaternion.copy(r.quaternion); n.scale.copy(r.scale); }
    });
    for (const { mesh, rest } of this._morphMeshes || []) rest.forEach((w, i) => { mesh.morphTargetInfluences[i] = w; });
  }

  _apply(pose, t) {
    const q = new Quaternion(), v = new Vector3();
    for (const p of pose) {
      const n = this._nodes[p.node], r = this._rest[p.node];
      if (!n) continue;
      if (p.translation) n.position.copy(r.position).lerp(v.fromArray(p.translation), t);
      if (p.rotation) n.quaternion.copy(r.quaternion).slerp(q.fromArray(p.rotation), t);
      if (p.scale) n.scale.copy(r.scale).lerp(v.fromArray(p.scale), t);
    }
  }

  _upgrade(mesh, options) {
    const skel = this._skeletons.get(mesh.skeleton) || { tex: this._curveTable };  // (no skin: the bones' term is compiled out)
    const morph = (this._morphMeshes || []).find((e) => e.mesh === mesh && e.uniforms);
    const list = Array.isArray(mesh.material) ? mesh.material : [mesh.material];
    const upgraded = list.map((m) => {
      if (!m || !(m.isMeshStandardMaterial || m.isMeshPhysicalMaterial)) return m;
      const owner = morph ? mesh : mesh.skeleton;   // a morph mesh's list is its own: its material too
      if (m.userData.wrinklesOwner && m.userData.wrinklesOwner !== owner) m = m.clone(); // another skeleton's or mesh's
      if (m.userData.wrinklesOwner === owner) return m;
      m.userData.wrinklesOwner = owner;
      if (!m.normalMap) m.normalMap = flatNormalMap();
      const uniforms = {
        wrinklesCurved: { value: skel.tex }, wrinklesMode: this._mode, wrinklesEnabled: this._enabled, wrinklesView: this._view,
        wrinklesCurveTable: { value: this._curveTable }, ...(morph ? morph.uniforms : {}),
      };
      this._maps.forEach((t, k) => { uniforms[`wrinklesMaps${k}`] = { value: t }; });
      const poses = this._poses, morphs = !!morph;
      const previous = m.onBeforeCompile;
      m.onBeforeCompile = (shader, renderer) => {
        if (previous) previous.call(m, shader, renderer);
        Object.assign(shader.uniforms, uniforms);
        shader.vertexShader = shader.vertexShader
          .replace('#include <common>', `#include <common>\n${VERTEX_PARS}${morphs ? MORPH_PARS : ''}`)
          .replace('#include <skinning_vertex>', `#include <skinning_vertex>\n${VERTEX_MAIN}`);
        shader.fragmentShader = shader.fragmentShader
          .replace('#include <common>', `#include <common>\n${fragmentPars(poses)}`)
          .replace('#include <normal_fragment_maps>', fragmentNormal(poses, this._blend))
          .replace('#include <map_fragment>', `#include <map_fragment>\n${FRAGMENT_INFLUENCE}`);
      };
      const key = m.customProgramCacheKey.bind(m);
      m.customProgramCacheKey = () => `${key()}|wrinkles:${poses}:${this._blend}:${morphs ? 'morphs' : ''}`;
      m.needsUpdate = true;
      this._materials.push(m);
      return m;
    });
    mesh.material = Array.isArray(mesh.material) ? upgraded : upgraded[0];
    if (options.frustumCulled === false) mesh.frustumCulled = false;
  }
}

/** Each joint's tail in its own frame (as wrinkles.rig.bones.tail_offsets): the mean of its child
 * nodes' rest translations, or for a leaf a point along +Y as far as the joint is from its parent. */
function tailOffsets(joints, nodes) {
  const isNode = new Set(nodes.filter(Boolean));
  const out = new Float64Array(3 * joints.length);
  joints.forEach((j, i) => {
    const kids = j.children.filter((k) => isNode.has(k));
    if (kids.length) {
      for (const k of kids) { out[3 * i] += k.position.x / kids.length; out[3 * i + 1] += k.position.y / kids.length; out[3 * i + 2] += k.position.z / kids.length; }
    } else {
      out[3 * i + 1] = j.position.length() || 0.01;
    }
  });
  return out;
}
