import { GBufferProbe, type DrawnGBuffer, type ProbePixel } from '../render/gbuffer-probe.ts';

/**
 * A frame that comes out entirely black or transparent where the scene covers the view: what a browser's GPU
 * regression looks like (WebKit point releases have shipped such), told once per scene as a warning. The check reads
 * back a grid of pixels of one lit frame and the relit G-buffer's coverage at the same pixels, asynchronously (the
 * frame never waits for it), a few frames after the scene is first drawn lit. Only relit scenes have a G-buffer to
 * say where the scene is; a colour scene is not checked.
 */
export interface RenderSuspectDetail {
  /** 'transparent': every covered pixel has α = 0; 'black': every one is rgb 0. */
  readonly reason: 'black' | 'transparent';
  /** Pixels of the grid the G-buffer says the scene covers, all of which came out so. */
  readonly covered: number;
  readonly sampled: number;
}

/** The lit frame checked: the first few may show a preview environment or a sort still arriving. */
export const SUSPECT_CHECK_FRAME = 3;
/** Pixels per side of the grid read back. */
export const SUSPECT_GRID = 8;
/** G-buffer coverage above which a pixel must show something. */
export const SUSPECT_MIN_COVERAGE = 0.5;
/** Fewest covered grid pixels for a verdict (a scene seen from afar covers too little to judge). */
export const SUSPECT_MIN_COVERED = 4;

/** The verdict on one frame: per pixel, the G-buffer's coverage and the output's 8-bit rgba. */
export function judgeFrame(
  samples: readonly { readonly coverage: number; readonly rgba: ArrayLike<number> }[],
): RenderSuspectDetail | null {
  const covered = samples.filter((s) => s.coverage >= SUSPECT_MIN_COVERAGE);
  if (covered.length < SUSPECT_MIN_COVERED) return null;
  const seen = { covered: covered.length, sampled: samples.length };
  if (covered.every((s) => s.rgba[3] === 0)) return { reason: 'transparent', ...seen };
  if (covered.every((s) => s.rgba[0] === 0 && s.rgba[1] === 0 && s.rgba[2] === 0)) return { reason: 'black', ...seen };
  return null;
}

/** Pixel centres of an n × n grid over a width × height frame. */
export function gridPixels(width: number, height: number, n = SUSPECT_GRID): ProbePixel[] {
  const pixels: ProbePixel[] = [];
  for (let j = 0; j < n; j++)
    for (let i = 0; i < n; i++)
      pixels.push({ x: Math.floor(((i + 0.5) * width) / n), y: Math.floor(((j + 0.5) * height) / n) });
  return pixels;
}

/** 8-bit colour targets the check reads (the canvas formats navigator.gpu prefers). */
const READABLE: ReadonlySet<GPUTextureFormat> = new Set(['bgra8unorm', 'rgba8unorm']);

/** One scene's check: counts its lit frames and, at SUSPECT_CHECK_FRAME, reads one back. */
export class RenderSuspectCheck {
  private frames = 0;
  private readonly probe: GBufferProbe;

  constructor(
    private readonly device: GPUDevice,
    private readonly onSuspect: (detail: RenderSuspectDetail) => void,
  ) {
    this.probe = new GBufferProbe(device);
  }

  /**
   * After a lit frame was drawn into `target` (submitted): at the checked frame, copies the grid's pixels of
   * `target` and reads the G-buffer there. A target the check cannot read (no COPY_SRC usage, another format) or a
   * colour scene (no G-buffer) skips the check.
   */
  afterFrame(target: GPUTexture, drawn: DrawnGBuffer | null): void {
    if (++this.frames !== SUSPECT_CHECK_FRAME) return;
    if (!drawn || !(target.usage & GPUTextureUsage.COPY_SRC) || !READABLE.has(target.format)) return;
    if (drawn.camera.width !== target.width || drawn.camera.height !== target.height) return;
    void this.read(target, drawn).catch(() => undefined);
  }

  private async read(target: GPUTexture, drawn: DrawnGBuffer): Promise<void> {
    const pixels = gridPixels(target.width, target.height);
    const staging = this.device.createBuffer({
      label: 'RenderSuspectCheck.pixels',
      size: pixels.length * 4,
      usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
    });
    try {
      // The colour now, in this frame's task: a canvas's texture is only readable until it is presented.
      const encoder = this.device.createCommandEncoder({ label: 'RenderSuspectCheck' });
      pixels.forEach((p, i) =>
        encoder.copyTextureToBuffer(
          { texture: target, origin: { x: p.x, y: p.y } },
          { buffer: staging, offset: i * 4 },
          { width: 1, height: 1 },
        ),
      );
      this.device.queue.submit([encoder.finish()]);
      const [coverage] = await Promise.all([this.probe.read(drawn, pixels), staging.mapAsync(GPUMapMode.READ)]);
      const bytes = new Uint8Array(staging.getMappedRange().slice(0));
      staging.unmap();
      const verdict = judgeFrame(
        coverage.map((c, i) => ({ coverage: c.alpha, rgba: bytes.subarray(i * 4, i * 4 + 4) })),
      );
      if (verdict) this.onSuspect(verdict);
    } finally {
      staging.destroy();
    }
  }
}
