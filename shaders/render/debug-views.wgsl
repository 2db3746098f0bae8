// The debug views' numbering: the order of DEBUG_VIEWS in src/render/shade-pass.ts.
// The debug view, a pipeline constant: each view is its own pipeline, so no pixel pays for a branch.
override VIEW: u32 = 0u;

const VIEW_SHADED: u32 = 0u;
const VIEW_BASE: u32 = 1u;
const VIEW_NORMAL: u32 = 2u;
const VIEW_ROUGHNESS: u32 = 3u;
const VIEW_REFLECTANCE: u32 = 4u;
const VIEW_ALBEDO: u32 = 5u;
const VIEW_ENV_AT_R: u32 = 6u;
const VIEW_ALPHA: u32 = 7u;
const VIEW_DEPTH: u32 = 8u;
