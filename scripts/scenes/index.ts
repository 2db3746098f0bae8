/** Scene registry for the generator: pure in-memory builders, one per output file. */
import { buildProductScene } from './product.ts';
import { type BuiltScene, type SceneDescription } from './scene.ts';
import { buildChromeSphereScene, buildSpheresScene } from './spheres.ts';

export { buildProductScene, CAR, PRODUCT_MATERIALS, SuperEllipsoid } from './product.ts';
export {
  buildChromeSphereScene,
  buildSpheresScene,
  CHROME_SPHERE,
  SPHERE_ROW,
  sphereRowCenters,
  sphereRowMaterials,
} from './spheres.ts';
export * from './scene.ts';
export { clampUnit, logit, normalFromQuat, quatFromNormal, sigmoid, UNIT_EPS, type Quat, type Vec3 } from './math.ts';
export { mulberry32 } from './prng.ts';

export interface SceneEntry {
  readonly name: string;
  readonly file: string;
  readonly build: () => BuiltScene;
}

export const SCENES: readonly SceneEntry[] = [
  { name: 'spheres', file: 'spheres.ply', build: buildSpheresScene },
  { name: 'chrome-sphere', file: 'chrome-sphere.ply', build: buildChromeSphereScene },
  { name: 'product', file: 'product.ply', build: buildProductScene },
];

/** Builds every scene in memory. */
export function buildAllScenes(): BuiltScene[] {
  return SCENES.map((s) => s.build());
}

/** JSON-able descriptions of every scene (builds them; ~1 s). */
export function describeScenes(): SceneDescription[] {
  return buildAllScenes().map((s) => s.description);
}
