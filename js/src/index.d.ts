// Types of wrinkles-three, for editors. The module is plain ES; see docs/guide/three.md.
import type { Object3D } from 'three';
import type { GLTF, GLTFLoaderPlugin, GLTFParser } from 'three/addons/loaders/GLTFLoader.js';

export const MAX_POSES: 4;
export const VIEWS: readonly ['shaded', 'influence'];
export const BLENDS: readonly ['whiteout', 'rnm'];
export const MODES: readonly ['paper', 'weighted'];

export type View = 'shaded' | 'influence';
export type Blend = 'whiteout' | 'rnm';
export type Mode = 'paper' | 'weighted';
export type Curve = (x: number) => number;
export type CurveSpec = 'theta' | 'linear' | 'smoothstep' | 'ease-in' | 'ease-out' | { x: number[]; y: number[] };

export interface WrinklesPluginOptions {
  /** Leave the skinned meshes' frustum culling on (default) or turn it off. */
  frustumCulled?: boolean;
}

/** The GLTFLoader plugin: `loader.register((parser) => new WrinklesPlugin(parser))`. */
export class WrinklesPlugin implements GLTFLoaderPlugin {
  constructor(parser: GLTFParser, options?: WrinklesPluginOptions);
  readonly name: string;
  readonly parser: GLTFParser;
  afterRoot(gltf: GLTF): Promise<void>;
}

/** What `gltf.userData.wrinkles` holds; undefined when the glb has no `extras.wrinkles`. */
export class WrinklesController {
  /** The glb's expression names. */
  readonly expressions: string[];
  /** The reference poses' names (at most 4), in order: pose 1 is red in the influence view, 2 green. */
  readonly referencePoses: string[];
  /** Eq. 4 of the last update(): per reference pose, alpha of each joint. */
  readonly alpha: Float64Array[];
  /** The modulation curve (Eq. 6, or the glb's table). */
  readonly curve: Curve;
  /** Each reference pose's curve (its own, or the glb's). */
  readonly curves: Curve[];
  /** The scene the glb loaded. */
  readonly root: Object3D;
  /** Wrinkles on, or off (the same frame without them). */
  enabled: boolean;
  /** 'shaded' or 'influence' (each vertex's coefficient: reference pose 1 red, 2 green). */
  view: View;
  /** Eq. 5's sum: 'paper' (lambda 1) or 'weighted' (by the skin weight). */
  mode: Mode;
  /** Eq. 8: 'whiteout' (the paper's) or 'rnm' (reoriented normal mapping). */
  blend: Blend;
  /** Pose the skeleton and the morph weights as an expression, `amount` of the way from rest (0: rest; default 1). */
  setExpression(name: string, amount?: number): void;
  /** Pose the skeleton and the morph weights as several expressions mixed, `{name: strength}` (offsets from rest added). */
  setExpressions(strengths: Record<string, number>): void;
  /** Eq. 4 from the bones as they are now, in the head bone's frame; once a frame, before rendering. */
  update(): void;
}

/** Draw textures of 4x4 texels or less as a neutral skin (sRGB) and a flat normal map (with
 * `untextured`, plain white materials too); how many were replaced. */
export function replacePlaceholderTextures(root: Object3D, skin?: [number, number, number], options?: { untextured?: boolean }): number;

/** The checked content of a glb's `extras.wrinkles`; throws an Error naming the problem. */
export function parseExtras(extras: unknown, json: object): object;

// the maths (also from 'wrinkles-three/maths')
export function theta(x: number): number;
export const CURVES: Record<'theta' | 'linear' | 'smoothstep' | 'ease-in' | 'ease-out', Curve>;
export function makeCurve(spec: CurveSpec): Curve;
export class BoneInfluence {
  constructor(neutral: ArrayLike<number>, reference: ArrayLike<number>[]);
  alpha(current: ArrayLike<number>): Float64Array[];
}
export function boneInfluence(neutral: ArrayLike<number>, current: ArrayLike<number>, reference: ArrayLike<number>[]): Float64Array[];
export function vertexCoefficients(
  alpha: ArrayLike<number>[], joints: ArrayLike<number>, weights: ArrayLike<number>, mode?: Mode, curve?: Curve,
): Float64Array[];
/** Where a morph reference pose's region starts and is whole, as fractions of its largest displacement. */
export const MORPH_REGION: readonly [number, number];
/** Eq. 4 for morphs, its constant part, as the vertex shader's attributes (V * 16 and V * 4). */
export function morphAttributes(
  reference: ArrayLike<number>[], tops: number[], neutral?: ArrayLike<number> | null, region?: readonly [number, number],
): { ref: Float32Array; zero: Float32Array };
/** The morph term per pose and vertex for a displacement (V * 3) from the undeformed mesh. */
export function morphCoefficients(
  attributes: { ref: Float32Array; zero: Float32Array }, displacement: ArrayLike<number>, poses: number, curve?: Curve,
): Float64Array[];
export function blendNormals(base: number[], maps: number[][], coefficients: number[], method?: Blend): number[];
