// Runtime lookup of the `studio` environment (src/ibl/studio-env.ts): linear radiance, stored pre-multiplied by a
// power of two `scale` (so the brightest texel fits f16); the caller passes inv_scale = 1/scale from a uniform.
// Prelude constants (src/ibl/studio-env-levels.ts, studioEnvWgslConstants): STUDIO_ENV_MAX_LOD = level count − 1,
// STUDIO_ENV_SPACING (0 perceptual, 1 alpha, 2 solid-angle) and STUDIO_ENV_LOD_MAPPING (0 curve, 1 alpha): what
// each means is StudioEnvSpacing / StudioEnvLodMapping there, and studioEnvLod is this file's float64 twin.
// STUDIO_ENV_LEVELS_PER_OCTAVE: the solid-angle spacing's levels per doubling of α (α_k = 2^((k − MAX_LOD)/P)).
// STUDIO_ENV_LEVEL_BLEND (0 linear, 1 geometric: StudioEnvLevelBlend) is how the two bracketing levels mix.
// STUDIO_ENV_LEVEL_SIZES / STUDIO_ENV_LEVEL_ROWS: every level's face size and the atlas row of its tiles (levels have
// their own sizes, not a mip chain's: planLevelAtlas in src/ibl/cube-atlas.ts lays them out).
// STUDIO_ENV_MIRROR_SOURCE (0 cube, 1 equirect: StudioEnvMirrorSource) is where level 0 is read; the read itself is
// studio_env_mirror, from common/studio-env-mirror.wgsl or the file studioEnvMirrorSources puts in its place.
#include "common/cube-load.wgsl"

// α of level k under the schedule's spacing (level 0 is the mirror, α = 0).
fn studio_env_level_alpha(k: f32) -> f32 {
  if (k <= 0.0) {
    return 0.0;
  }
  let t = min(k / STUDIO_ENV_MAX_LOD, 1.0);
  if (STUDIO_ENV_SPACING == 1u) {
    return t;
  }
  if (STUDIO_ENV_SPACING == 2u) {
    return exp2((min(k, STUDIO_ENV_MAX_LOD) - STUDIO_ENV_MAX_LOD) / STUDIO_ENV_LEVELS_PER_OCTAVE);
  }
  let pr = 1.0 - sqrt(max(1.0 - t, 0.0));
  return pr * pr;
}

// The spacing's own inverse: Filament's lod = MAX_LOD · r · (2 − r) for the perceptual spacing (the exact inverse of
// its pr = 1 − sqrt(1 − lod/MAX_LOD)), MAX_LOD · α for the α spacing, MAX_LOD + log2 α above level 1 for the
// solid-angle one (linear in α below it). Roughness r (perceptual, α = r²) clamped to [0, 1].
fn studio_env_curve_lod(r: f32) -> f32 {
  if (STUDIO_ENV_SPACING == 1u) {
    return STUDIO_ENV_MAX_LOD * r * r;
  }
  if (STUDIO_ENV_SPACING == 2u) {
    let a1 = exp2((1.0 - STUDIO_ENV_MAX_LOD) / STUDIO_ENV_LEVELS_PER_OCTAVE);
    let a = r * r;
    return select(STUDIO_ENV_MAX_LOD + STUDIO_ENV_LEVELS_PER_OCTAVE * log2(max(a, 1e-30)), a / a1, a < a1);
  }
  return STUDIO_ENV_MAX_LOD * r * (2.0 - r);
}

fn studio_env_lod(roughness: f32) -> f32 {
  let r = clamp(roughness, 0.0, 1.0);
  let lod = studio_env_curve_lod(r);
  if (STUDIO_ENV_LOD_MAPPING == 0u) {
    return lod;
  }
  if (STUDIO_ENV_LOD_MAPPING == 2u) {
    // mirror-tail: below level 1, the share of level 1 is (α/α_1)², the lobe's tail (StudioEnvLodMapping).
    let t = r * r / studio_env_level_alpha(1.0);
    return select(lod, min(t * t, 1.0), lod < 1.0);
  }
  // The same level pair, mixed linearly in α.
  let k = min(floor(lod), STUDIO_ENV_MAX_LOD - 1.0);
  let a0 = studio_env_level_alpha(k);
  let a1 = studio_env_level_alpha(k + 1.0);
  return k + clamp((r * r - a0) / max(a1 - a0, 1e-12), 0.0, 1.0);
}

// One bilinear read of level `level`'s tile: as cube_atlas_bilinear (common/cube-atlas.wgsl), at the tile the prelude's
// tables place (a border texel holds the neighbouring face's texel, so the read is seamless).
fn studio_env_level_bilinear(atlas: texture_2d<f32>, env_sampler: sampler, face: u32, coords: vec2f, level: u32) -> vec3f {
  let dims = vec2f(textureDimensions(atlas));
  let size = STUDIO_ENV_LEVEL_SIZES[level];
  let origin = vec2f(f32(face * (size + 2u)), f32(STUDIO_ENV_LEVEL_ROWS[level]));
  let p = (coords * 0.5 + 0.5) * f32(size);
  return textureSampleLevel(atlas, env_sampler, (origin + 1.0 + p) / dims, 0.0).rgb;
}

#include "common/studio-env-mirror.wgsl"

// Level `level` along r: the mirror read for level 0, its atlas tile otherwise.
fn studio_env_level(atlas: texture_2d<f32>, env_sampler: sampler, face: u32, coords: vec2f, r: vec3f, level: u32) -> vec3f {
  if (level == 0u) {
    return studio_env_mirror(atlas, env_sampler, face, coords, r);
  }
  return studio_env_level_bilinear(atlas, env_sampler, face, coords, level);
}

// Prefiltered radiance along r for roughness: the two levels that bracket studio_env_lod, each read bilinearly, mixed
// by hand (no filtering across levels is asked of the GPU, so levels of any face size mix). `atlas` is the
// environment's bordered 2D atlas of its levels (src/ibl/cube-atlas.ts; `env_sampler` linear, clamped): the seamless
// cube_load_trilinear of the precompute up to the GPU's filtering-weight precision (hardware cube filtering is not
// trusted: see cube-load.wgsl).
fn sample_studio_env(atlas: texture_2d<f32>, env_sampler: sampler, r: vec3f, roughness: f32, inv_scale: f32) -> vec3f {
  let face = cube_face_of(r);
  let coords = cube_face_coords(face, r);
  let l = clamp(studio_env_lod(roughness), 0.0, STUDIO_ENV_MAX_LOD);
  let l0 = floor(l);
  let lo = studio_env_level(atlas, env_sampler, face, coords, r, u32(l0));
  if (l - l0 <= 0.0) {
    return lo * inv_scale;
  }
  let hi = studio_env_level_bilinear(atlas, env_sampler, face, coords, u32(l0) + 1u);
  // The mirror-tail mix is linear by its derivation (core + tail), whatever the blend between filtered levels.
  if (STUDIO_ENV_LEVEL_BLEND == 1u && !(STUDIO_ENV_LOD_MAPPING == 2u && l0 == 0.0)) {
    // Linear in log radiance (StudioEnvLevelBlend); the floor keeps a black texel from taking the other level to 0·∞.
    let floor_value = vec3f(1e-6);
    return exp2(mix(log2(max(lo, floor_value)), log2(max(hi, floor_value)), l - l0)) * inv_scale;
  }
  return mix(lo, hi, l - l0) * inv_scale;
}
