import type { BuiltEnvironment } from './environment-source.ts';

/** Bytes per texel of the formats environment textures are made in; any other counts as the widest (rgba32float). */
const TEXEL_BYTES: Readonly<Partial<Record<GPUTextureFormat, number>>> = {
  rgba16float: 8,
  rgba32float: 16,
  rgba8unorm: 4,
  r16float: 2,
  rg16float: 4,
};
const WIDEST_TEXEL_BYTES = 16;

/** The bytes a texture holds: every mip level and array layer (a 3D texture's depth halves with its mips too). */
export function textureBytes(texture: GPUTexture): number {
  const perTexel = TEXEL_BYTES[texture.format] ?? WIDEST_TEXEL_BYTES;
  let texels = 0;
  for (let level = 0; level < texture.mipLevelCount; level++) {
    const depth =
      texture.dimension === '3d' ? Math.max(1, texture.depthOrArrayLayers >> level) : texture.depthOrArrayLayers;
    texels += Math.max(1, texture.width >> level) * Math.max(1, texture.height >> level) * depth;
  }
  return texels * perTexel * texture.sampleCount;
}

/**
 * The GPU bytes one built environment holds: the atlas the shading samples, the cube or level textures where kept,
 * and the sky. The device's BRDF LUT is shared by every environment and not counted.
 */
export function environmentBytes(environment: BuiltEnvironment): number {
  const textures = new Set<GPUTexture>();
  const maps = environment.maps;
  if (maps) {
    textures.add(maps.environment.atlas.texture);
    if (maps.mode === 'reference' && maps.environment.texture) textures.add(maps.environment.texture);
    if (maps.mode === 'studio') for (const t of maps.environment.levelTextures ?? []) textures.add(t);
    if (maps.sky) textures.add(maps.sky);
  }
  if (environment.sky) textures.add(environment.sky);
  let bytes = 0;
  for (const t of textures) bytes += textureBytes(t);
  return bytes;
}
