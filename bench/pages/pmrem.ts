// Page script for bench/pmrem.bench.ts: the same HDR map (decoded by our RGBE decoder) prefiltered by three.js's
// PMREMGenerator on its WebGPU renderer and by our studio profile, in one headless Chromium. Each build is timed
// from its first command to onSubmittedWorkDone of its device (the first build of each includes pipeline creation).
// three's PMREM texels are read back for the bench to score against the float64 reference. Exposes window.pmremBench.
import * as THREE from 'three/webgpu';
import { decodeRgbe } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { buildEnvironmentMaps, destroyEnvironmentMaps } from '../../src/ibl/environment.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { prepareStudioSource } from '../../src/ibl/studio-env-source.ts';
import type { StudioEnvironmentOptions } from '../../src/ibl/studio-env.ts';
import { safariLikeDeviceDescriptor } from '../../src/gpu/safari-like.ts';

export interface PmremLevel {
  readonly size: number;
  /** three's roughness for the level (α = roughness²), PMREMGenerator.lodToRoughness. */
  readonly roughness: number;
}

export interface PmremBuild {
  readonly version: string;
  readonly adapter: string;
  /** Wall ms of each build, the first one cold. */
  readonly threeMs: number[];
  readonly levels: PmremLevel[];
  /** Our studio build per variant (the defaults and cheaper schedules), each scored on its own levels. */
  readonly ours: { name: string; ms: number[]; levels: PmremLevel[] }[];
}

export interface OurVariant {
  readonly name: string;
  readonly options: StudioEnvironmentOptions;
}

export interface PmremBenchApi {
  build(hdrUrl: string, builds: number, variants: readonly OurVariant[]): Promise<PmremBuild>;
  /** Radiance (RGB) of the last three.js PMREM or our last studio cube at (level, face, x, y) texels, flattened. */
  texels(which: string, probes: readonly { level: number; face: number; x: number; y: number }[]): Promise<number[]>;
}

declare global {
  interface Window {
    pmremBench?: PmremBenchApi;
  }
}

// Static in three r187, not yet in @types/three.
const lodToRoughness = (lod: number, maxLod: number): number =>
  (THREE.PMREMGenerator as unknown as { lodToRoughness(lod: number, maxLod: number): number }).lodToRoughness(
    lod,
    maxLod,
  );

interface Cube {
  device: GPUDevice;
  /** Level k = mip k of `texture` (three.js's chain), or its own texture `levels[k]` (ours). */
  texture: GPUTexture;
  levels?: readonly GPUTexture[];
  /** Stored value = radiance · scale. */
  scale: number;
}
/** 'three', or our variant's name. */
const last = new Map<string, Cube>();

window.pmremBench = {
  async build(hdrUrl, builds, variants) {
    const image = decodeRgbe(new Uint8Array(await (await fetch(hdrUrl)).arrayBuffer()));
    // three gets the same sanitised radiance our build starts from (non-finite and negative values replaced).
    const source0 = prepareStudioSource(image);
    const rgba = new Float32Array(image.width * image.height * 4);
    for (let i = 0; i < image.width * image.height; i++) {
      for (let c = 0; c < 3; c++) rgba[4 * i + c] = source0.image.data[3 * i + c] / source0.scale;
      rgba[4 * i + 3] = 1;
    }
    const renderer = new THREE.WebGPURenderer({ antialias: false });
    await renderer.init();
    const device = (renderer.backend as unknown as { device: GPUDevice }).device;
    const source = new THREE.DataTexture(rgba, image.width, image.height, THREE.RGBAFormat, THREE.FloatType);
    source.mapping = THREE.EquirectangularReflectionMapping;
    source.colorSpace = THREE.LinearSRGBColorSpace;
    source.magFilter = THREE.LinearFilter;
    source.minFilter = THREE.LinearFilter;
    source.generateMipmaps = false;
    source.needsUpdate = true;
    const pmrem = new THREE.PMREMGenerator(renderer);
    const threeMs: number[] = [];
    let target: THREE.RenderTarget | null = null;
    for (let b = 0; b < builds; b++) {
      target?.dispose();
      await device.queue.onSubmittedWorkDone();
      const t0 = performance.now();
      target = pmrem.fromEquirectangular(source);
      await device.queue.onSubmittedWorkDone();
      threeMs.push(performance.now() - t0);
    }
    const texture = (renderer.backend as unknown as { get(t: unknown): { texture: GPUTexture } }).get(
      target!.texture,
    ).texture;
    const mips = target!.texture.mipmaps.length;
    const levels = Array.from({ length: mips }, (_, lod) => ({
      size: texture.width >> lod,
      roughness: lodToRoughness(lod, mips - 1),
    }));
    last.set('three', { device, texture, scale: 1 });

    // Ours on a Safari-like device of its own, the same image already decoded.
    const adapter = await navigator.gpu.requestAdapter();
    if (!adapter) throw new Error('no WebGPU adapter');
    const ourDevice = await adapter.requestDevice(safariLikeDeviceDescriptor('pmrem bench'));
    const ours: PmremBuild['ours'] = [];
    for (const variant of variants) {
      const ms: number[] = [];
      let maps: ReturnType<typeof buildEnvironmentMaps> | null = null;
      for (let b = 0; b < builds; b++) {
        if (maps) destroyEnvironmentMaps(maps);
        await ourDevice.queue.onSubmittedWorkDone();
        const t0 = performance.now();
        maps = buildEnvironmentMaps(ourDevice, image, 'studio', { studio: variant.options, keepCube: true });
        await ourDevice.queue.onSubmittedWorkDone();
        ms.push(performance.now() - t0);
      }
      if (maps?.mode !== 'studio' || !maps.environment.levelTextures)
        throw new Error('studio maps with their level textures expected');
      const levels = maps.environment.levelTextures;
      last.set(variant.name, { device: ourDevice, texture: levels[0], levels, scale: maps.environment.scale });
      ours.push({
        name: variant.name,
        ms,
        levels: maps.environment.levels.map((l) => ({ size: l.size, roughness: l.roughness })),
      });
    }
    const info = adapter.info;
    return { version: THREE.REVISION, adapter: `${info.vendor} ${info.architecture}`.trim(), threeMs, levels, ours };
  },

  async texels(which, probes) {
    const cube = last.get(which);
    if (!cube) throw new Error('build() first');
    const byLevel = new Map<number, Float32Array>();
    const out: number[] = [];
    for (const p of probes) {
      let data = byLevel.get(p.level);
      if (!data) {
        data = cube.levels
          ? await readHalfTextureLevel(cube.device, cube.levels[p.level], 4, 0)
          : await readHalfTextureLevel(cube.device, cube.texture, 4, p.level);
        byLevel.set(p.level, data);
      }
      const size = cube.levels ? cube.levels[p.level].width : cube.texture.width >> p.level;
      const i = ((p.face * size + p.y) * size + p.x) * 4;
      out.push(data[i] / cube.scale, data[i + 1] / cube.scale, data[i + 2] / cube.scale);
    }
    return out;
  },
};
