import { composeWgsl } from '../gpu/wgsl-compose.ts';
import { SHADER_SOURCES } from '../gpu/shader-sources.ts';
import {
  backgroundVec4,
  shadeInputEntries,
  STUDIO_SHADE_LAYOUT,
  writeShadeFrameHead,
  type ShadeFrameHead,
} from './shade-uniform.ts';
import { writeUniform } from '../gpu/uniform-layout.ts';
import { BindGroupCache } from './bind-group-cache.ts';
import { drawFullscreen } from './fullscreen-draw.ts';
import type { StudioEnvironment } from '../ibl/studio-env.ts';
import {
  STUDIO_ENV_LEVEL_BLEND,
  STUDIO_ENV_LEVELS_PER_OCTAVE,
  STUDIO_ENV_LOD_MAPPING,
  STUDIO_ENV_SPACING,
  STUDIO_ENV_MIRROR_BINDING,
  STUDIO_ENV_MIRROR_SOURCE,
  studioEnvMirrorSources,
  studioEnvWgslConstants,
} from '../ibl/studio-env-levels.ts';
import { DEBUG_VIEWS, type DebugView } from './shade-pass.ts';
import {
  DEFAULT_TONE_MAP,
  TONE_MAP_CURVES,
  TONE_MAPS,
  toneMapCurve,
  type ToneMap,
  type ToneMapCurve,
} from './tonemap.ts';
import { gbufferLayoutWgsl, type GBufferLayout } from './gbuffer-pass.ts';

/**
 * The fullscreen shading pass of `studio` mode (shaders/render/shade-studio.wgsl), a sibling of ReferenceShadePass
 * with the same inputs and bindings except the environment: Ref-Gaussian's split-sum shading in linear HDR on the
 * G-buffer sums (base and albedo through the exact sRGB EOTF), the studio environment's prefiltered radiance ×
 * intensity, × 2^EV, a tone map (Khronos PBR Neutral by default; Narkowicz's ACES fit, AgX, Reinhard or a clamp: src/render/tonemap.ts)
 * and the sRGB OETF, into an 8-bit target; over the sky (linear, tone-mapped with the object), a solid colour
 * (display space, as given) or nothing (premultiplied). One pipeline per (debug view, tone map, environment level count), made on first use;
 * its bind group is made again only when an input view or texture is another object than last frame's.
 */

/** The views whose output goes through exposure and the tone map; the others show raw G-buffer quantities. */
const TONE_MAPPED_VIEWS: ReadonlySet<DebugView> = new Set<DebugView>(['shaded', 'env']);

/** Bytes of the uniform (STUDIO_SHADE_LAYOUT: ShadeFrame's fields, then exposure, intensity and 1/scale). */
export const STUDIO_SHADE_UNIFORM_BYTES = STUDIO_SHADE_LAYOUT.size;

export interface StudioShadeInputs {
  /** base, normal, albedo, surface (GBufferPass order). */
  readonly gbuffer: readonly GPUTextureView[];
  /** What the pass reads of the environment: its atlas, levels, scale and (when not the defaults) lookup schedule. */
  readonly environment: Pick<StudioEnvironment, 'atlas' | 'levels' | 'scale'> &
    Partial<
      Pick<
        StudioEnvironment,
        'spacing' | 'lodMapping' | 'levelBlend' | 'levelsPerOctave' | 'mirrorSource' | 'mirrorTexture'
      >
    >;
  readonly brdfLut: GPUTexture;
  /** The linear equirect × the environment's scale (studioSkyTexture), needed when the background is the environment. */
  readonly sky?: GPUTextureView;
}

/** What the shading module's lookup depends on: the levels' face sizes and the schedule (studio-env-levels.ts). */
type StudioShadeLookup = StudioShadeInputs['environment'];

function lookupKey(l: StudioShadeLookup): string {
  return `${l.levels.map((v) => v.size).join(',')}/${l.spacing ?? STUDIO_ENV_SPACING}/${l.lodMapping ?? STUDIO_ENV_LOD_MAPPING}/${l.levelBlend ?? STUDIO_ENV_LEVEL_BLEND}/${l.levelsPerOctave ?? STUDIO_ENV_LEVELS_PER_OCTAVE}/${mirrorOf(l)}`;
}

/** The equirect mirror needs its texture: without one the lookup reads level 0 of the atlas. */
function mirrorOf(l: StudioShadeLookup): 'cube' | 'equirect' {
  return (l.mirrorSource ?? STUDIO_ENV_MIRROR_SOURCE) === 'equirect' && l.mirrorTexture ? 'equirect' : 'cube';
}

export interface StudioShadeFrame extends ShadeFrameHead {
  /**
   * Solid background in display sRGB [0, 1] (composited after the tone map, so it shows exactly as given),
   * 'environment' (the sky: linear radiance × intensity, exposed and tone-mapped with the object), or null for
   * transparent.
   */
  readonly background: readonly [number, number, number] | 'environment' | null;
  /** Exposure in stops: the linear colour is multiplied by 2^exposureEv before the tone map. */
  readonly exposureEv: number;
  /** Multiplies the environment's radiance (1 = as stored). */
  readonly intensity: number;
  readonly toneMap: ToneMap;
}

/** Writes the uniform's contents for one frame into `u` (STUDIO_SHADE_UNIFORM_BYTES), in place. */
function writeStudioShadeUniform(
  u: ArrayBuffer,
  frame: StudioShadeFrame,
  environment: Pick<StudioEnvironment, 'scale'>,
): void {
  writeShadeFrameHead(u, frame);
  writeUniform(STUDIO_SHADE_LAYOUT, u, {
    background: backgroundVec4(frame.background),
    light: [2 ** frame.exposureEv, frame.intensity, 1 / environment.scale, 0],
  });
}

export class StudioShadePass {
  private readonly device: GPUDevice;
  private readonly format: GPUTextureFormat;
  /** One module per (environment levels: their count and sizes are prelude constants, background kind). */
  private readonly modules = new Map<string, GPUShaderModule>();
  /** Keyed by a number made of the pipeline's choices (no string is built per frame). */
  private readonly pipelines = new Map<string, GPURenderPipeline>();
  private readonly bindGroups = new BindGroupCache();
  private readonly uniform: GPUBuffer;
  /** The uniform's contents, written in place each frame (writeBuffer copies them at once). */
  private readonly uniformData = new ArrayBuffer(STUDIO_SHADE_UNIFORM_BYTES);
  private readonly sampler: GPUSampler;
  private readonly layout: GBufferLayout;

  /** `layout`: the G-buffer layout it decodes (GBufferPass's). */
  constructor(device: GPUDevice, format: GPUTextureFormat, layout: GBufferLayout = 'precise') {
    this.device = device;
    this.format = format;
    this.layout = layout;
    this.uniform = device.createBuffer({
      label: 'StudioShadePass.uniform',
      size: STUDIO_SHADE_UNIFORM_BYTES,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    // The LUT as the reference reads it: linear + clamp, texel centres at (i + ½)/256.
    this.sampler = device.createSampler({
      label: 'StudioShadePass.lutSampler',
      magFilter: 'linear',
      minFilter: 'linear',
    });
  }

  /** The sky variant binds the equirect; the solid one has no such binding at all. */
  private module(lookup: StudioShadeLookup, background: 'sky' | 'solid'): GPUShaderModule {
    const levelCount = lookup.levels.length;
    const key = `${lookupKey(lookup)}/${background}`;
    let m = this.modules.get(key);
    if (!m) {
      const layout = gbufferLayoutWgsl(this.layout);
      const sources = {
        ...SHADER_SOURCES,
        ...layout.sources,
        ...studioEnvMirrorSources(mirrorOf(lookup)),
        'render/shade-studio-background-select.wgsl': `#include "render/background-studio-${background}.wgsl"\n`,
      };
      m = this.device.createShaderModule({
        label: `StudioShadePass.levels${levelCount}.${background}.${this.layout}`,
        code: composeWgsl(
          'render/shade-studio.wgsl',
          sources,
          studioEnvWgslConstants(
            levelCount,
            lookup.spacing,
            lookup.lodMapping,
            lookup.levels.map((l) => l.size),
            lookup.levelBlend,
            lookup.levelsPerOctave,
            mirrorOf(lookup),
          ) + layout.prelude,
        ),
      });
      this.modules.set(key, m);
    }
    return m;
  }

  private pipeline(
    view: DebugView,
    toneMap: ToneMapCurve,
    lookup: StudioShadeLookup,
    background: 'sky' | 'solid',
    materialOverride: boolean,
  ): GPURenderPipeline {
    const levelCount = lookup.levels.length;
    const choice =
      (DEBUG_VIEWS.indexOf(view) * TONE_MAP_CURVES.length + TONE_MAP_CURVES.indexOf(toneMap)) * 2 +
      (background === 'sky' ? 1 : 0);
    const key = `${lookupKey(lookup)}/${choice * 2 + (materialOverride ? 1 : 0)}`;
    let p = this.pipelines.get(key);
    if (!p) {
      const module = this.module(lookup, background);
      p = this.device.createRenderPipeline({
        label: `StudioShadePass.${view}/${toneMap}/${levelCount}/${background}${materialOverride ? '/override' : ''}`,
        layout: 'auto',
        vertex: { module, entryPoint: 'vs_fullscreen' },
        fragment: {
          module,
          entryPoint: 'fs_main',
          targets: [{ format: this.format }],
          constants: {
            VIEW: DEBUG_VIEWS.indexOf(view),
            TONE_MAP: TONE_MAP_CURVES.indexOf(toneMap),
            MATERIAL_OVERRIDE: materialOverride ? 1 : 0,
          },
        },
        primitive: { topology: 'triangle-list' },
      });
      this.pipelines.set(key, p);
    }
    return p;
  }

  /**
   * Records the pass into `encoder`. The uniform is written through the queue at once, so submit before encoding
   * this pass again with another frame (as with ReferenceShadePass).
   */
  encode(
    encoder: GPUCommandEncoder,
    target: GPUTextureView,
    inputs: StudioShadeInputs,
    frame: StudioShadeFrame,
    view: DebugView = 'shaded',
    timestampWrites?: GPURenderPassTimestampWrites,
  ): void {
    if (inputs.gbuffer.length !== 4)
      throw new Error(`StudioShadePass: expected 4 G-buffer views, got ${inputs.gbuffer.length}`);
    if (!DEBUG_VIEWS.includes(view)) throw new Error(`StudioShadePass: unknown debug view "${String(view)}"`);
    const toneMap = frame.toneMap ?? DEFAULT_TONE_MAP;
    if (!TONE_MAPS.includes(toneMap))
      throw new Error(`StudioShadePass: unknown tone map "${String(toneMap)}" (expected ${TONE_MAPS.join(', ')})`);
    if (!Number.isFinite(frame.exposureEv) || !Number.isFinite(frame.intensity)) {
      throw new Error(
        `StudioShadePass: exposure (${frame.exposureEv}) and intensity (${frame.intensity}) must be finite`,
      );
    }
    writeStudioShadeUniform(this.uniformData, frame, inputs.environment);
    this.device.queue.writeBuffer(this.uniform, 0, this.uniformData);
    // Only the shaded and env views tone-map: the other views share one pipeline whatever the tone map.
    const sky = frame.background === 'environment';
    if (sky && !inputs.sky) throw new Error('StudioShadePass: the environment background needs the sky texture');
    const pipeline = this.pipeline(
      view,
      TONE_MAPPED_VIEWS.has(view) ? toneMapCurve(toneMap) : DEFAULT_TONE_MAP,
      inputs.environment,
      sky ? 'sky' : 'solid',
      !!frame.materialOverride,
    );
    const skyView = sky ? inputs.sky! : null;
    const atlas = inputs.environment.atlas.view;
    const [base, normal, albedo, surface] = inputs.gbuffer;
    const mirror = mirrorOf(inputs.environment) === 'equirect' ? inputs.environment.mirrorTexture! : null;
    const bindGroup = this.bindGroups.get(
      pipeline,
      [base, normal, albedo, surface, atlas, inputs.brdfLut, skyView, mirror],
      () =>
        this.device.createBindGroup({
          label: 'StudioShadePass.bindGroup',
          layout: pipeline.getBindGroupLayout(0),
          entries: [
            ...shadeInputEntries(inputs.gbuffer, atlas, inputs.brdfLut, this.sampler, this.uniform, skyView),
            ...(mirror
              ? [
                  {
                    binding: STUDIO_ENV_MIRROR_BINDING,
                    resource: mirror.createView({ label: 'StudioShadePass.mirror' }),
                  },
                ]
              : []),
          ],
        }),
    );
    drawFullscreen(encoder, `StudioShadePass.${view}`, target, pipeline, bindGroup, timestampWrites);
  }

  destroy(): void {
    this.uniform.destroy();
  }
}
