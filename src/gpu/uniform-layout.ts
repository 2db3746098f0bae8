/** The WGSL types a uniform field may have (the project's structs use no others). */
export type UniformType = 'f32' | 'u32' | 'vec2f' | 'vec3f' | 'vec4f' | 'vec4u' | 'mat4x4f';

export interface UniformField {
  /** Byte offset in the struct. */
  readonly offset: number;
  readonly type: UniformType;
  /** Elements of an `array<type, count>` field; absent for a single value. */
  readonly count?: number;
}

/**
 * The byte layout of one WGSL uniform struct as a table: the code that fills the buffer writes through it, and
 * tests/gpu/uniform-layouts.test.ts checks it against the struct in shaders/ by WGSL's alignment rules
 * (https://www.w3.org/TR/WGSL/#alignment-and-size), so TS and WGSL cannot drift apart.
 */
export interface UniformLayout<F extends string = string> {
  /** The WGSL struct's name. */
  readonly struct: string;
  /** The file below shaders/ that declares it. */
  readonly shader: string;
  /** WGSL's size of the struct in bytes. */
  readonly size: number;
  /** By the WGSL member's name in camelCase, in declaration order. */
  readonly fields: { readonly [K in F]: UniformField };
}

/** Each field's components in order (an array's elements one after another). */
export type UniformValues<F extends string> = { readonly [K in F]?: number | ArrayLike<number> };

const COMPONENTS: Readonly<Record<UniformType, number>> = {
  f32: 1,
  u32: 1,
  vec2f: 2,
  vec3f: 3,
  vec4f: 4,
  vec4u: 4,
  mat4x4f: 16,
};
const INTEGER_TYPES: ReadonlySet<UniformType> = new Set<UniformType>(['u32', 'vec4u']);

/** Writes `values` at their fields' offsets in `target`: u32 types as integers, the others as f32. */
export function writeUniform<F extends string>(
  layout: UniformLayout<F>,
  target: ArrayBufferLike,
  values: UniformValues<F>,
): void {
  for (const name of Object.keys(values) as F[]) {
    const value = values[name] as number | ArrayLike<number> | undefined;
    if (value === undefined) continue;
    const field = layout.fields[name];
    const data = typeof value === 'number' ? [value] : value;
    // Arrays here hold vec4s, whose stride is their size, so an array's elements are contiguous.
    const room = COMPONENTS[field.type] * (field.count ?? 1);
    if (data.length > room)
      throw new RangeError(`${layout.struct}.${name}: ${data.length} values for ${room} components`);
    const view = INTEGER_TYPES.has(field.type)
      ? new Uint32Array(target, field.offset, data.length)
      : new Float32Array(target, field.offset, data.length);
    view.set(data);
  }
}

/** A zeroed buffer of the struct's size, or `minBytes` if larger, holding `values`. */
export function packUniform<F extends string>(
  layout: UniformLayout<F>,
  values: UniformValues<F>,
  minBytes = 0,
): ArrayBuffer {
  const buffer = new ArrayBuffer(Math.max(layout.size, minBytes));
  writeUniform(layout, buffer, values);
  return buffer;
}
