// The studio shading pass's environment lookup, evaluated at given (direction, roughness) queries: the same
// sample_studio_env (common/studio-env.wgsl) and the same sampler settings as shade-studio.wgsl, so the IBL report
// scores what the shading pass reads (level choice, trilinear mix, atlas filtering), not a CPU copy of it.
// Prelude constant: STUDIO_ENV_MAX_LOD (src/ibl/studio-env-levels.ts, studioEnvWgslConstants).
#include "common/studio-env.wgsl"

struct ProbeParams {
  // Number of queries, and 1/scale of the environment (what the shading pass passes as u.light.z).
  count: u32,
  inv_scale: f32,
}

@group(0) @binding(0) var env_atlas: texture_2d<f32>;
@group(0) @binding(1) var env_sampler: sampler;
// Query i: xyz = direction (any length), w = perceptual roughness.
@group(0) @binding(2) var<storage, read> queries: array<vec4f>;
@group(0) @binding(3) var<storage, read_write> radiance: array<vec4f>;
@group(0) @binding(4) var<uniform> params: ProbeParams;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3u) {
  if (id.x >= params.count) {
    return;
  }
  let q = queries[id.x];
  radiance[id.x] = vec4f(sample_studio_env(env_atlas, env_sampler, normalize(q.xyz), q.w, params.inv_scale), 1.0);
}
