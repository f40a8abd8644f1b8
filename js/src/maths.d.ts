export { theta, CURVES, makeCurve, BoneInfluence, boneInfluence, vertexCoefficients, blendNormals } from './index.js';
export function positionsInHead(worlds: ArrayLike<number>, headWorld: ArrayLike<number>, mode?: 'origin' | 'tail', tails?: ArrayLike<number> | null): Float64Array;
export function invertAffine(m: ArrayLike<number>): Float64Array;
export function rnm(base: number[], detail: number[]): number[];
