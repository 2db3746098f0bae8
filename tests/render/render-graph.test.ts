import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createSafariLikeDevice } from '../gpu/dawn-device.ts';
import { withErrorScopes } from '../gpu/webgpu-common.ts';
import { expectCode } from '../helpers/expect-code.ts';
import { readHalfTextureLevel } from '../../src/gpu/read-half-texture.ts';
import { RenderGraph, type RenderGraphOptions, type RenderGraphPass } from '../../src/render/render-graph.ts';

// ---- a fake device that records texture creation, destruction and submits ---------------------------------

interface FakeTexture {
  readonly label: string;
  readonly width: number;
  readonly height: number;
  readonly format: GPUTextureFormat;
  readonly usage: number;
  destroyed: boolean;
  createView(descriptor?: GPUTextureViewDescriptor): { label: string };
  destroy(): void;
}

function fakeDevice() {
  const textures: FakeTexture[] = [];
  const state = { submits: 0, encoders: 0 };
  const device = {
    createTexture(d: GPUTextureDescriptor): FakeTexture {
      const [width, height] = d.size as [number, number];
      const t: FakeTexture = {
        label: d.label ?? '',
        width,
        height,
        format: d.format,
        usage: d.usage,
        destroyed: false,
        createView: (v) => ({ label: v?.label ?? '' }),
        destroy: () => void (t.destroyed = true),
      };
      textures.push(t);
      return t;
    },
    createCommandEncoder: () => (state.encoders++, { finish: () => ({}) }),
    queue: { submit: () => void state.submits++, onSubmittedWorkDone: () => Promise.resolve() },
  };
  return { device: device as unknown as GPUDevice, textures, state };
}

/** Lets releaseAfterSubmittedWork (onSubmittedWorkDone().then) run. */
const settle = (): Promise<void> => new Promise((resolve) => setTimeout(resolve, 0));

const RT = 0x10; // GPUTextureUsage.RENDER_ATTACHMENT; the fake device does not care
const OUTPUT = { output: { createView: () => ({}) } as unknown as GPUTexture };

/** A pass that only logs its name when executed. */
function pass<S>(name: string, spec: Omit<RenderGraphPass<S>, 'name' | 'execute'>, log?: string[]): RenderGraphPass<S> {
  return { name, ...spec, execute: () => void log?.push(name) };
}

const graphOf = <S>(options: RenderGraphOptions<S>) => new RenderGraph<S>(fakeDevice().device, options);

// ---- 1. ordering -------------------------------------------------------------------------------------------

describe('RenderGraph: order', () => {
  it('orders sort upload → G-buffer → shade + sky → present from dependencies, whatever the declaration order', () => {
    const log: string[] = [];
    const { device } = fakeDevice();
    const passes: RenderGraphPass<null>[] = [
      pass('present', { reads: ['hdr'], writes: ['output'] }, log),
      pass('sky', { reads: ['environment', 'gbuffer.depth'], writes: ['hdr'], after: ['shade'] }, log),
      pass('shade', { reads: ['gbuffer.normal', 'gbuffer.depth', 'environment'], transients: { hdr: { format: 'rgba16float', usage: RT } } }, log),
      pass('gbuffer', {
        reads: ['splats', 'order'],
        transients: { 'gbuffer.normal': { format: 'rgba16float', usage: RT }, 'gbuffer.depth': { format: 'r32float', usage: RT } },
      }, log),
      pass('sort-upload', { writes: ['order'] }, log),
    ];
    const graph = new RenderGraph(device, { passes, imports: ['splats', 'order', 'environment'], outputs: ['output'] });
    const order = ['sort-upload', 'gbuffer', 'shade', 'sky', 'present'];
    expect(graph.order).toEqual(order);
    expect(graph.plan.order).toEqual(order);
    const imports = { ...OUTPUT, splats: {} as GPUBuffer, order: {} as GPUBuffer, environment: {} as GPUTextureView };
    expect(graph.frame({ settings: null, size: { width: 4, height: 4 }, version: {}, imports })).toBe(true);
    expect(log).toEqual(order);
    expect(graph.plan.passes).toEqual(order);
    expect([...graph.plan.transients].sort()).toEqual(['gbuffer.depth', 'gbuffer.normal', 'hdr']);
  });

  it('keeps declaration order for independent passes', () => {
    const t = { format: 'rgba8unorm', usage: RT } as const;
    const graph = graphOf<null>({
      passes: [
        pass('z', { reads: ['t1'], writes: ['out'] }), // needs x
        pass('c', { writes: ['out2'] }),
        pass('y', { writes: ['out3'] }),
        pass('x', { transients: { t1: t } }),
        pass('a', { writes: ['out4'] }),
      ],
      outputs: ['out', 'out2', 'out3', 'out4'],
    });
    expect(graph.order).toEqual(['c', 'y', 'x', 'z', 'a']);
  });
});

// ---- 2. errors ---------------------------------------------------------------------------------------------

describe('RenderGraph: errors', () => {
  it('a cycle names its passes and resources', () => {
    const t = { format: 'rgba8unorm', usage: RT } as const;
    const e = expectCode(() => graphOf<null>({
      passes: [
        pass('first', { reads: ['loop.b'], transients: { 'loop.a': t } }),
        pass('second', { reads: ['loop.a'], transients: { 'loop.b': t } }),
        pass('present', { reads: ['loop.b'], writes: ['output'] }),
      ],
      outputs: ['output'],
    }), 'internal');
    expect(e.message).toMatch(/cycle/);
    for (const name of ["'first'", "'second'", "'loop.a'", "'loop.b'"]) expect(e.message).toContain(name);
    expect(e.message).not.toContain("'present'");
  });

  it('an `after` cycle is a cycle too', () => {
    const e = expectCode(() => graphOf<null>({
      passes: [pass('p', { writes: ['output'], after: ['q'] }), pass('q', { writes: ['output2'], after: ['p'] })],
      outputs: ['output', 'output2'],
    }), 'internal');
    expect(e.message).toMatch(/cycle: 'p' -\(after\)-> 'q' -\(after\)-> 'p'|cycle: 'q' -\(after\)-> 'p' -\(after\)-> 'q'/);
  });

  it('a read of a resource nobody writes or imports names the pass and resource', () => {
    const e = expectCode(() => graphOf<null>({ passes: [pass('shade', { reads: ['gbuffer.normal'], writes: ['output'] })], outputs: ['output'] }), 'internal');
    expect(e.message).toContain("pass 'shade' reads 'gbuffer.normal'");
    // imported: fine
    expect(() => graphOf<null>({ passes: [pass('shade', { reads: ['gbuffer.normal'], writes: ['output'] })], imports: ['gbuffer.normal'], outputs: ['output'] })).not.toThrow();
  });

  it('two writers of one resource need an order', () => {
    const hdr = { hdr: { format: 'rgba16float', usage: RT } } as const;
    const passes = (after?: string[]): RenderGraphPass<null>[] => [
      pass('shade', { transients: hdr }),
      pass('sky', { writes: ['hdr'], after }),
      pass('present', { reads: ['hdr'], writes: ['output'] }),
    ];
    const e = expectCode(() => graphOf({ passes: passes(), outputs: ['output'] }), 'internal');
    for (const name of ["'hdr'", "'shade'", "'sky'"]) expect(e.message).toContain(name);
    expect(graphOf({ passes: passes(['shade']), outputs: ['output'] }).order).toEqual(['shade', 'sky', 'present']);
  });

  it('other misconfigurations', () => {
    const t = { format: 'rgba8unorm', usage: RT } as const;
    expect(expectCode(() => graphOf<null>({ passes: [pass('a', { writes: ['output'] }), pass('a', { writes: ['output'] })], outputs: ['output'] }), 'internal').message).toContain("two passes are named 'a'");
    expect(expectCode(() => graphOf<null>({ passes: [pass('a', { writes: ['nowhere'] })] }), 'internal').message).toContain("pass 'a' writes 'nowhere'");
    expect(expectCode(() => graphOf<null>({ passes: [pass('a', { transients: { x: t } }), pass('b', { transients: { x: t } })] }), 'internal').message).toContain("transient 'x' is declared by two passes, 'a' and 'b'");
    expect(expectCode(() => graphOf<null>({ passes: [pass('a', { writes: ['output'], after: ['ghost'] })], outputs: ['output'] }), 'internal').message).toContain("'ghost'");
    expect(expectCode(() => graphOf<null>({ passes: [], outputs: ['output'] }), 'internal').message).toContain("output 'output' is written by no pass");
  });

  it('frame errors: missing import, undeclared access, undeclared import', () => {
    const size = { width: 2, height: 2 };
    const g = graphOf<null>({ passes: [pass('present', { reads: ['environment'], writes: ['output'] })], imports: ['environment'], outputs: ['output'] });
    expect(expectCode(() => g.frame({ settings: null, size, version: {}, imports: OUTPUT }), 'internal').message).toContain("pass 'present' uses import 'environment'");
    expect(expectCode(() => g.frame({ settings: null, size, version: {}, imports: { ...OUTPUT, environment: {} as GPUTextureView, extra: {} as GPUBuffer } }), 'internal').message).toContain("'extra'");

    const sneaky = new RenderGraph<null>(fakeDevice().device, {
      passes: [{ name: 'sneaky', writes: ['output'], execute: (_e, r) => void r.buffer('splats') }],
      imports: ['splats'],
      outputs: ['output'],
    });
    const e = expectCode(() => sneaky.frame({ settings: null, size, version: {}, imports: { ...OUTPUT, splats: {} as GPUBuffer } }), 'internal');
    expect(e.message).toContain("pass 'sneaky' uses 'splats', which it does not declare");
  });
});

// ---- 3. culling ----------------------------------------------------------------------------------------------

interface Toggles {
  overlay: boolean;
  bloom: boolean;
}

/** present → output; an optional overlay (with its own producer) and a bloom pass nobody reads. */
function cullingGraph(device: GPUDevice, log: string[]) {
  const rgba = { format: 'rgba8unorm', usage: RT } as const;
  return new RenderGraph<Toggles>(device, {
    passes: [
      pass('shade', { transients: { hdr: { format: 'rgba16float', usage: RT } } }, log),
      pass('present', { reads: ['hdr'], writes: ['output'] }, log),
      pass('overlay-lines', { transients: { 'overlay.lines': { ...rgba, size: [64, 32] } } }, log),
      pass('overlay', { reads: ['overlay.lines'], writes: ['output'], after: ['present'], enabled: (ctx) => ctx.settings.overlay }, log),
      pass('bloom', { reads: ['hdr'], transients: { 'bloom.half': rgba }, enabled: (ctx) => ctx.settings.bloom }, log),
    ],
    outputs: ['output'],
  });
}

describe('RenderGraph: culling', () => {
  it('skips a disabled pass and everything only it needs; allocates their transients only while needed', async () => {
    const log: string[] = [];
    const { device, textures } = fakeDevice();
    const g = cullingGraph(device, log);
    const size = { width: 8, height: 8 };
    const run = (settings: Toggles) => {
      log.length = 0;
      g.frame({ settings, size, version: { ...settings }, imports: OUTPUT });
    };

    run({ overlay: false, bloom: false });
    expect(log).toEqual(['shade', 'present']);
    expect(g.plan.disabled).toEqual(['overlay', 'bloom']);
    expect(g.plan.culled).toEqual(['overlay-lines']);
    expect([...g.plan.transients]).toEqual(['hdr']);
    expect(textures.map((t) => t.label)).toEqual(['RenderGraph.hdr']);

    run({ overlay: true, bloom: false });
    expect(log).toEqual(['shade', 'present', 'overlay-lines', 'overlay']);
    expect([...g.plan.transients].sort()).toEqual(['hdr', 'overlay.lines']);
    const lines = textures.find((t) => t.label === 'RenderGraph.overlay.lines')!;
    expect([lines.width, lines.height]).toEqual([64, 32]);

    run({ overlay: false, bloom: true }); // bloom is enabled but nobody reads bloom.half: culled, not allocated
    expect(log).toEqual(['shade', 'present']);
    expect(g.plan.culled).toEqual(['overlay-lines', 'bloom']);
    expect([...g.plan.transients]).toEqual(['hdr']);
    await settle();
    expect(lines.destroyed).toBe(true);
    expect(textures.filter((t) => !t.destroyed).map((t) => t.label)).toEqual(['RenderGraph.hdr']);
    expect(textures.some((t) => t.label === 'RenderGraph.bloom.half')).toBe(false);

    g.dispose();
    await settle();
    expect(textures.every((t) => t.destroyed)).toBe(true);
    expect(expectCode(() => g.frame({ settings: { overlay: false, bloom: false }, size, version: {} }), 'internal').message).toContain('dispose');
  });

  it('a needed pass reading a transient whose every writer is disabled is an error', () => {
    const g = graphOf<{ shade: boolean }>({
      passes: [
        pass('shade', { transients: { hdr: { format: 'rgba16float', usage: RT } }, enabled: (ctx) => ctx.settings.shade }),
        pass('present', { reads: ['hdr'], writes: ['output'] }),
      ],
      outputs: ['output'],
    });
    const e = expectCode(() => g.frame({ settings: { shade: false }, size: { width: 1, height: 1 }, version: {}, imports: OUTPUT }), 'internal');
    expect(e.message).toContain("pass 'present' reads transient 'hdr', but every pass that writes it ('shade') is disabled");
  });

  it('a disabled writer of an import keeps it (sort upload off when the order did not change)', () => {
    const log: string[] = [];
    const g = graphOf<{ newOrder: boolean }>({
      passes: [
        pass('sort-upload', { writes: ['order'], enabled: (ctx) => ctx.settings.newOrder }, log),
        pass('draw', { reads: ['order'], writes: ['output'] }, log),
      ],
      imports: ['order'],
      outputs: ['output'],
    });
    const imports = { ...OUTPUT, order: {} as GPUBuffer };
    g.frame({ settings: { newOrder: true }, size: { width: 1, height: 1 }, version: { v: 1 }, imports });
    g.frame({ settings: { newOrder: false }, size: { width: 1, height: 1 }, version: { v: 2 }, imports });
    expect(log).toEqual(['sort-upload', 'draw', 'draw']);
  });
});

// ---- 4. transient allocation -------------------------------------------------------------------------------

describe('RenderGraph: re-running only what changed (dependsOn)', () => {
  // sort → gbuffer (transient) → shade (transient) → present (output). gbuffer depends on the camera, shade on the
  // camera and the look, the output pass on nothing declared (it writes the output: it always runs).
  function dependentGraph(device: GPUDevice, log: string[]) {
    return new RenderGraph<null>(device, {
      passes: [
        pass('gbuffer', { transients: { gbuffer: { format: 'rgba16float', usage: RT } }, dependsOn: ['camera'] }, log),
        pass('shade', { reads: ['gbuffer'], transients: { hdr: { format: 'rgba16float', usage: RT } }, dependsOn: ['camera', 'look'] }, log),
        pass('present', { reads: ['hdr'], writes: ['output'] }, log),
      ],
      outputs: ['output'],
    });
  }

  it('re-records a pass only when its keys, its inputs, its transients or the size changed', () => {
    const log: string[] = [];
    const { device, textures } = fakeDevice();
    const g = dependentGraph(device, log);
    let size = { width: 8, height: 8 };
    const run = (camera: number, look: string, extra: Record<string, unknown> = {}) => {
      log.length = 0;
      g.frame({ settings: null, size, version: { camera, look, ...extra }, imports: OUTPUT });
      return [...log];
    };
    expect(run(1, 'a')).toEqual(['gbuffer', 'shade', 'present']);
    expect(run(1, 'a')).toEqual([]); // nothing changed: nothing recorded
    expect(run(1, 'b')).toEqual(['shade', 'present']);
    expect(g.plan.kept).toEqual(['gbuffer']);
    expect(run(1, 'b', { output: 'next swap-chain texture' })).toEqual(['present']); // a key nobody declares
    expect(run(2, 'b', { output: 'next swap-chain texture' })).toEqual(['gbuffer', 'shade', 'present']);
    const created = textures.length;
    size = { width: 4, height: 4 };
    expect(run(2, 'b', { output: 'next swap-chain texture' })).toEqual(['gbuffer', 'shade', 'present']); // resized
    expect(textures.length).toBe(created + 2);
    g.invalidate();
    expect(run(2, 'b', { output: 'next swap-chain texture' })).toEqual(['gbuffer', 'shade', 'present']);
  });

  it('a pass that was not needed for a while runs again when needed, whatever the keys did meanwhile', () => {
    const log: string[] = [];
    const { device } = fakeDevice();
    const g = new RenderGraph<{ overlay: boolean }>(device, {
      passes: [
        pass('base', { transients: { hdr: { format: 'rgba16float', usage: RT } }, dependsOn: ['camera'] }, log),
        pass('present', { reads: ['hdr'], writes: ['output'] }, log),
        pass('lines', { transients: { lines: { format: 'rgba8unorm', usage: RT } }, dependsOn: ['camera'] }, log),
        pass('overlay', { reads: ['lines'], writes: ['output'], after: ['present'], enabled: (ctx) => ctx.settings.overlay }, log),
      ],
      outputs: ['output'],
    });
    const run = (camera: number, overlay: boolean) => {
      log.length = 0;
      g.frame({ settings: { overlay }, size: { width: 2, height: 2 }, version: { camera, overlay }, imports: OUTPUT });
      return [...log];
    };
    expect(run(1, true)).toEqual(['base', 'present', 'lines', 'overlay']);
    expect(run(1, false)).toEqual(['present']);
    expect(g.plan.kept).toEqual(['base']);
    expect(g.plan.culled).toEqual(['lines']);
    expect(run(2, false)).toEqual(['base', 'present']);
    expect(run(2, true)).toEqual(['present', 'lines', 'overlay']);
    expect(g.plan.kept).toEqual(['base']);
  });

  it('refuses a dependsOn key the frame does not give', () => {
    const { device } = fakeDevice();
    const g = dependentGraph(device, []);
    expect(expectCode(() => g.frame({ settings: null, size: { width: 2, height: 2 }, version: { look: 'a' }, imports: OUTPUT }), 'internal').message).toContain("'camera'");
  });
});

describe('RenderGraph: transient textures', () => {
  it('are created once, reused, recreated on target size or descriptor change, and labelled RenderGraph.<name>', async () => {
    const { device, textures } = fakeDevice();
    const seen: GPUTexture[] = [];
    const g = new RenderGraph<{ hdrFormat: GPUTextureFormat }>(device, {
      passes: [
        {
          name: 'shade',
          transients: {
            hdr: (ctx) => ({ format: ctx.settings.hdrFormat, usage: RT }),
            lut: { format: 'rg16float', usage: RT, size: [32, 32] },
          },
          execute: (_e, r) => void seen.push(r.texture('hdr')),
        },
        pass('present', { reads: ['hdr', 'lut'], writes: ['output'] }),
      ],
      outputs: ['output'],
    });
    const frame = (width: number, height: number, hdrFormat: GPUTextureFormat, n: number) =>
      g.frame({ settings: { hdrFormat }, size: { width, height }, version: { n }, imports: OUTPUT });

    frame(16, 8, 'rgba16float', 1);
    frame(16, 8, 'rgba16float', 2);
    frame(16, 8, 'rgba16float', 3);
    expect(textures.map((t) => [t.label, t.width, t.height])).toEqual([['RenderGraph.hdr', 16, 8], ['RenderGraph.lut', 32, 32]]);
    expect(new Set(seen).size).toBe(1);

    frame(20, 10, 'rgba16float', 3); // resize: hdr follows the target, the fixed-size lut stays
    expect(textures.map((t) => [t.label, t.width, t.height])).toEqual([['RenderGraph.hdr', 16, 8], ['RenderGraph.lut', 32, 32], ['RenderGraph.hdr', 20, 10]]);
    expect(seen[3]).toBe(textures[2]);
    await settle();
    expect(textures.map((t) => t.destroyed)).toEqual([true, false, false]);

    frame(20, 10, 'rgba32float', 4); // descriptor change
    await settle();
    expect(textures.length).toBe(4);
    expect([textures[3].format, textures[3].width, textures[2].destroyed]).toEqual(['rgba32float', 20, true]);
    expect(g.transientTexture('hdr')).toBe(textures[3]);
  });
});

// ---- 5 and 6: a real Dawn device ------------------------------------------------------------------------------

let device: GPUDevice;
let submits = 0;
beforeAll(async () => {
  ({ device } = await createSafariLikeDevice('render-graph'));
  const submit = device.queue.submit.bind(device.queue);
  device.queue.submit = (buffers: Iterable<GPUCommandBuffer>) => {
    submits++;
    submit(buffers);
  };
});
afterAll(() => device?.destroy());

interface Look {
  color: readonly [number, number, number, number];
}

/** clear: clears transient rgba16float 'hdr'; present: copies it into the imported 'output' texture. */
function clearAndCopy(d: GPUDevice): RenderGraph<Look> {
  return new RenderGraph<Look>(d, {
    passes: [
      {
        name: 'present',
        reads: ['hdr'],
        writes: ['output'],
        execute: (encoder, r, ctx) =>
          encoder.copyTextureToTexture({ texture: r.texture('hdr') }, { texture: r.texture('output') }, [ctx.size.width, ctx.size.height]),
      },
      {
        name: 'clear',
        transients: { hdr: { format: 'rgba16float', usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC } },
        execute: (encoder, r, ctx) => {
          const [red, g, b, a] = ctx.settings.color;
          encoder.beginRenderPass({ colorAttachments: [{ view: r.view('hdr'), loadOp: 'clear', storeOp: 'store', clearValue: { r: red, g, b, a } }] }).end();
        },
      },
    ],
    outputs: ['output'],
  });
}

function outputTexture(width: number, height: number): GPUTexture {
  return device.createTexture({ label: 'test.output', size: [width, height], format: 'rgba16float', usage: GPUTextureUsage.COPY_DST | GPUTextureUsage.COPY_SRC });
}

describe('RenderGraph on Dawn', () => {
  it('renders on demand: the same inputs record nothing; any change or invalidate() renders again', async () => {
    const g = clearAndCopy(device);
    let output = outputTexture(4, 4);
    let acquired = 0;
    const imports = () => (acquired++, { output });
    const look: Look = { color: [1, 0, 0, 1] };
    const camera = { version: 0 };
    const environment = { id: 'park' };
    let size = { width: 4, height: 4 };
    const frame = () => g.frame({ settings: look, size, version: { camera: camera.version, environment, settings: look }, imports });

    const start = submits;
    expect(frame()).toBe(true);
    expect(submits - start).toBe(1);
    expect(frame()).toBe(false);
    expect(frame()).toBe(false);
    expect([submits - start, acquired, g.plan.frames]).toEqual([1, 1, 1]); // the output was not even acquired

    camera.version++;
    expect(frame()).toBe(true);
    expect(frame()).toBe(false);
    environment.id = 'studio'; // same object, mutated: not a change (version keys compare by identity)
    expect(frame()).toBe(false);
    g.invalidate();
    expect(frame()).toBe(true);
    expect(frame()).toBe(false);
    expect(g.frame({ settings: look, size, version: { camera: camera.version, environment: { id: 'studio' }, settings: look }, imports })).toBe(true);
    expect(g.frame({ settings: look, size, version: { camera: camera.version, environment, settings: look }, imports })).toBe(true);
    expect(frame()).toBe(false);
    const look2: Look = { color: [0, 1, 0, 1] };
    expect(g.frame({ settings: look2, size, version: { camera: camera.version, environment, settings: look2 }, imports })).toBe(true);
    expect(frame()).toBe(true); // back to `look`
    output.destroy();
    output = outputTexture(6, 2);
    size = { width: 6, height: 2 };
    expect(frame()).toBe(true);
    expect(frame()).toBe(false);
    expect(g.frame({ settings: look, size: { width: 0, height: 2 }, version: {}, imports })).toBe(false); // nothing to draw into
    expect(frame()).toBe(false);
    expect([submits - start, acquired]).toEqual([8, 8]);
    await device.queue.onSubmittedWorkDone();
    g.dispose();
    output.destroy();
  });

  it('clears a transient rgba16float target and copies it into the imported output', async () => {
    const width = 5, height = 3;
    const g = clearAndCopy(device);
    const output = outputTexture(width, height);
    try {
      await withErrorScopes(device, 'render graph frame', () => {
        expect(g.frame({ settings: { color: [0.25, 0.5, 2, 1] }, size: { width, height }, version: {}, imports: { output } })).toBe(true);
      });
      expect(g.plan.passes).toEqual(['clear', 'present']);
      expect(g.transientTexture('hdr')!.label).toBe('RenderGraph.hdr');
      const texels = await readHalfTextureLevel(device, output, 4);
      expect(texels.length).toBe(width * height * 4);
      for (let i = 0; i < width * height; i++) expect([...texels.subarray(i * 4, i * 4 + 4)]).toEqual([0.25, 0.5, 2, 1]);

      // resized: the transient follows, the old one is released after the submitted work
      const bigger = outputTexture(7, 4);
      await withErrorScopes(device, 'resized frame', () => {
        expect(g.frame({ settings: { color: [0, 0, 1, 0.5] }, size: { width: 7, height: 4 }, version: {}, imports: { output: bigger } })).toBe(true);
      });
      expect([g.transientTexture('hdr')!.width, g.transientTexture('hdr')!.height]).toEqual([7, 4]);
      const resized = await readHalfTextureLevel(device, bigger, 4);
      expect([...resized.subarray(resized.length - 4)]).toEqual([0, 0, 1, 0.5]);
      bigger.destroy();
    } finally {
      await device.queue.onSubmittedWorkDone();
      g.dispose();
      output.destroy();
    }
  });
});
