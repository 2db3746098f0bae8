import { RelightError } from '../../errors.ts';
import type { SplatKind } from '../../format/splat-kind.ts';
import { COMPONENT, asObject, type AccessorReader, type AccessorRule, type JsonObject } from './gltf-accessors.ts';

/**
 * The decode side of RELIGHT_gaussian_splatting_material, our vendor extension of KHR_gaussian_splatting that makes
 * a glTF splat primitive relightable (docs/COMPACT-FORMAT.md,
 * docs/schema/RELIGHT_gaussian_splatting_material.schema.json).
 * It sits in the primitive's `KHR_gaussian_splatting.extensions`, as that spec asks of extensions that extend it,
 * and says two things: the splats are 2D surfels (SCALE.z is 0; the normal is the rotation's local +Z), and, with
 * `model: "ref-gaussian"`, each splat carries a Ref-Gaussian material in three attributes (values in [0, 1], after
 * the sigmoid): ALBEDO (ori_color, the F0 tint), REFLECTANCE (refl_strength) and ROUGHNESS.
 * The glTF reader calls `planRelightMaterial` once per primitive, opens the attributes it names with
 * `RELIGHT_MATERIAL_RULES`, checks them (`checkRelightMaterial`), then decodes them with its other attributes
 * (src/loader/formats/gltf.ts, `emitAccessorRows`) into the rows' material logits.
 */
export const RELIGHT_MATERIAL_EXTENSION = 'RELIGHT_gaussian_splatting_material';

/** The one shading model defined: refgaussian.md §2.3 (final = (1 − refl)·base + specular). */
export const RELIGHT_MATERIAL_MODEL = 'ref-gaussian';

/** Attribute semantics, prefixed with the extension's name as KHR_gaussian_splatting recommends. */
export const RELIGHT_MATERIAL_ATTRIBUTES = {
  albedo: `${RELIGHT_MATERIAL_EXTENSION}:ALBEDO`,
  reflectance: `${RELIGHT_MATERIAL_EXTENSION}:REFLECTANCE`,
  roughness: `${RELIGHT_MATERIAL_EXTENSION}:ROUGHNESS`,
} as const;

const UNIT_STORAGES = [
  { componentType: COMPONENT.FLOAT, normalized: false },
  { componentType: COMPONENT.UNSIGNED_BYTE, normalized: true },
  { componentType: COMPONENT.UNSIGNED_SHORT, normalized: true },
] as const;

/** Every material value lies in [0, 1]: float, or unsigned byte / short normalized. */
export const RELIGHT_MATERIAL_RULES = {
  albedo: { type: 'VEC3', storages: UNIT_STORAGES },
  reflectance: { type: 'SCALAR', storages: UNIT_STORAGES },
  roughness: { type: 'SCALAR', storages: UNIT_STORAGES },
} as const satisfies Record<keyof typeof RELIGHT_MATERIAL_ATTRIBUTES, AccessorRule>;

/** What the extension says about one primitive, from the JSON alone. */
export interface RelightPrimitivePlan {
  /** '2dgs' (surfels, colour only) or 'ref-gaussian' (surfels with material). */
  readonly kind: SplatKind;
  /** The splats are surfels: read two scales (SCALE.x, SCALE.y) into the row; SCALE.z is 0. */
  readonly surfels: true;
  /** Accessor indices of the material attributes, or null for colour-only surfels. */
  readonly material: { readonly albedo: unknown; readonly reflectance: unknown; readonly roughness: unknown } | null;
}

const malformed = (message: string): never => {
  throw new RelightError('format-malformed', `glTF: ${message}`);
};

/**
 * The extension's plan for a primitive whose KHR_gaussian_splatting object is `khr`, or null where the primitive
 * does not use it (or uses it without surfels: then it is a plain 3DGS primitive). A model other than
 * "ref-gaussian" is a later version's material: the primitive is read in its captured colour, as any viewer
 * without the extension would.
 */
export function planRelightMaterial(
  khr: JsonObject,
  attributes: JsonObject,
  where: string,
): RelightPrimitivePlan | null {
  const inner =
    khr.extensions === undefined ? {} : asObject(khr.extensions, `${where}'s KHR_gaussian_splatting.extensions`);
  if (inner[RELIGHT_MATERIAL_EXTENSION] === undefined) return null;
  const what = `${where}'s ${RELIGHT_MATERIAL_EXTENSION}`;
  const ext = asObject(inner[RELIGHT_MATERIAL_EXTENSION], what);
  const surfels = ext.surfels ?? false;
  if (typeof surfels !== 'boolean') malformed(`${what}.surfels must be true or false`);
  const model = ext.model;
  if (model !== undefined && typeof model !== 'string') malformed(`${what}.model must be a string`);
  if (model !== undefined && !surfels) {
    malformed(`${what} has a material model but not surfels: true; materials are defined for surfels only`);
  }
  if (!surfels) return null;
  if (model !== RELIGHT_MATERIAL_MODEL) return { kind: '2dgs', surfels: true, material: null };
  const names = RELIGHT_MATERIAL_ATTRIBUTES;
  for (const name of Object.values(names)) {
    if (attributes[name] === undefined) {
      malformed(`${where} uses the "${RELIGHT_MATERIAL_MODEL}" material but lacks the attribute ${name}`);
    }
  }
  return {
    kind: 'ref-gaussian',
    surfels: true,
    material: {
      albedo: attributes[names.albedo],
      reflectance: attributes[names.reflectance],
      roughness: attributes[names.roughness],
    },
  };
}

/** Random access to one decoded material attribute: what gltf-accessors.ts's openAccessor returns. */
export type MaterialAccessor = Pick<AccessorReader, 'count' | 'components' | 'read'>;

export interface RelightMaterialAccessors {
  readonly albedo: MaterialAccessor;
  readonly reflectance: MaterialAccessor;
  readonly roughness: MaterialAccessor;
}

type Shape = Pick<AccessorReader, 'count' | 'components'>;
type MaterialShapes = { readonly [name in keyof RelightMaterialAccessors]: Shape };

/** Checks the opened material attributes against the primitive's splat count (POSITION's) before any is read. */
export function checkRelightMaterial(accessors: MaterialShapes, count: number, where: string): void {
  for (const name of ['albedo', 'reflectance', 'roughness'] as const) {
    const accessor = accessors[name];
    const what = `${where}'s ${RELIGHT_MATERIAL_ATTRIBUTES[name]}`;
    const components = name === 'albedo' ? 3 : 1;
    if (accessor.components !== components) {
      malformed(`${what} has ${accessor.components} components, not ${components}`);
    }
    if (accessor.count !== count) {
      const n = (v: number) => v.toLocaleString('en-US');
      malformed(`${what} has ${n(accessor.count)} elements but POSITION has ${n(count)}`);
    }
  }
}
