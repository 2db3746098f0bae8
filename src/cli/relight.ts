import { closeSync, createReadStream, openSync, readFileSync, readSync, statSync, writeFileSync } from 'node:fs';
import { loadDawn, MissingDawnError } from './dawn.ts';
import { siblingFileResolver } from './sibling-files.ts';
import { RelightError } from '../errors.ts';
import { parseSource } from '../loader/load-pipeline.ts';
import type { ByteSource } from '../util/byte-source.ts';
import { formatSceneSummary, summarizeScene } from '../loader/inspect.ts';
import { guessUpAxis } from '../loader/up-axis.ts';
import { decodeRgbeSource } from '../ibl/rgbe/rgbe-source.ts';
import { encodePfm } from '../ibl/rgbe/rgbe-pfm.ts';
import { sanitizeRadiance } from '../ibl/rgbe/rgbe-sanitize.ts';
import { formatHdrSummary, summarizeHdr } from '../ibl/rgbe/rgbe-summary.ts';
import { decodeEnvironmentBytes, type DecodedEnvironment } from '../ibl/environment-decode.ts';
import { formatEnvironmentSummary, summarizeEnvironment } from '../ibl/environment-summary.ts';
import type { RgbeImage } from '../ibl/rgbe/rgbe-image.ts';
import type { GBufferLayout } from '../render/gbuffer-pass.ts';

const USAGE = `usage: relight inspect <splat file> [--json]
       relight hdr <file.hdr> [--json] [--pfm out.pfm]
       relight ibl-report <file.hdr> [--json] [--quick] [--probes N] [--base-size N] [--roughness-steps N]
       relight convert <splat file> <out.glb> [--quality high|medium|low] [--sh-degree 0-3] [--check-size N]
       relight render <splat file> --environment-image <file.hdr> --camera "eye=x,y,z;target=x,y,z;up=x,y,z;fovy=deg"
                      --size WxH --mode reference|studio
                      [--debug-view shaded|base|normal|roughness|reflectance|albedo|env|alpha|depth]
                      [--exposure k (linear)] [--intensity k] [--tone-mapping neutral|commerce|aces|agx|reinhard|linear] [--studio-size 16…512] (studio)
                      [--reflectance F --roughness R] (uniform material in place of the trained one)
                      [--gbuffer precise|compact] (the relit G-buffer: 24 or 16 B per pixel)
                      [--environment-rotation deg] [--up-axis auto|y|-y|z]
                      [--background white|black|environment|transparent|#rrggbb] [--skybox-image <file.hdr>]
                      --out frame.png (--skybox-image: drawn behind; it lights too without --environment-image)
         (the flags the element also has take its attribute's name, values and units: src/viewer/options.ts,
          except that --environment-image is a file path here and --gbuffer has no auto; a scene without material,
          3DGS or 2DGS, shows its captured colour: no --mode; --environment-image only for --background environment;
          <file.hdr> may be any environment format: .hdr, .exr, gain-map JPEG, JPEG, PNG, WebP, told by its bytes)`;

/** A file on disk as the same chunked ByteSource the worker gets from fetch. */
function fileSource(path: string): ByteSource & { close(): void } {
  let size: number;
  try {
    const st = statSync(path);
    if (!st.isFile()) throw new Error('not a file');
    size = st.size;
  } catch {
    throw new RelightError('fetch-failed', `cannot read "${path}": no such file`);
  }
  const stream = createReadStream(path, { highWaterMark: 1 << 20 });
  return { totalBytes: size, chunks: stream as AsyncIterable<Uint8Array>, close: () => stream.destroy() };
}

/** Reads a splat file of any supported format from disk through the same readers the worker uses. */
async function parseSplatFile(path: string) {
  const source = fileSource(path);
  try {
    return await parseSource(source, { resolve: siblingFileResolver(path) });
  } finally {
    source.close();
  }
}

async function inspect(args: string[]): Promise<void> {
  const json = args.includes('--json');
  const files = args.filter((a) => !a.startsWith('--'));
  const unknown = args.filter((a) => a.startsWith('--') && a !== '--json');
  if (files.length !== 1 || unknown.length > 0) throw new UsageError(USAGE);
  const parsed = await parseSplatFile(files[0]);
  const summary = summarizeScene(parsed, parsed.cloud);
  process.stdout.write(json ? JSON.stringify(summary) + '\n' : formatSceneSummary(files[0], summary) + '\n');
}

/** Streams a Radiance .hdr from disk through the same incremental decoder the worker uses. */
async function decodeHdrFile(path: string) {
  const source = fileSource(path);
  try {
    return await decodeRgbeSource(source);
  } finally {
    source.close();
  }
}

/** True when the file starts like a Radiance file ("#?"): it streams through the RGBE decoder. */
function isRgbeFile(path: string): boolean {
  let fd: number;
  try {
    fd = openSync(path, 'r');
  } catch {
    throw new RelightError('fetch-failed', `cannot read "${path}": no such file`);
  }
  try {
    const head = new Uint8Array(2);
    return readSync(fd, head, 0, 2, 0) === 2 && head[0] === 0x23 && head[1] === 0x3f;
  } finally {
    closeSync(fd);
  }
}

/** Any environment file (format by its bytes): a Radiance file streams, others are read whole and decoded. */
async function decodeEnvironmentFile(path: string): Promise<RgbeImage | DecodedEnvironment> {
  if (isRgbeFile(path)) return decodeHdrFile(path);
  let bytes: Uint8Array;
  try {
    bytes = readFileSync(path);
  } catch {
    throw new RelightError('fetch-failed', `cannot read "${path}": no such file`);
  }
  return decodeEnvironmentBytes(bytes);
}

/** `relight hdr`: decode, optionally write the raw decoded image as PFM, sanitise, summarise. */
async function hdr(args: string[]): Promise<void> {
  let json = false;
  let pfm: string | null = null;
  const files: string[] = [];
  for (let i = 0; i < args.length; i++) {
    const a = args[i];
    if (a === '--json') json = true;
    else if (a === '--pfm' && i + 1 < args.length && pfm === null) pfm = args[++i];
    else if (a.startsWith('--')) throw new UsageError(USAGE);
    else files.push(a);
  }
  if (files.length !== 1) throw new UsageError(USAGE);
  const image = await decodeEnvironmentFile(files[0]);
  if (pfm !== null) {
    // After orientation and exposure, before sanitising: what the decoder produced.
    try {
      writeFileSync(pfm, encodePfm(image));
    } catch (e) {
      throw new UsageError(
        `relight: cannot write "${pfm}": ${e instanceof Error ? e.message.split('\n')[0] : String(e)}`,
      );
    }
  }
  if (!('header' in image)) {
    const format = image.format as Exclude<DecodedEnvironment['format'], 'rgbe'>;
    const summary = summarizeEnvironment(image, format, sanitizeRadiance(image.data));
    process.stdout.write(json ? JSON.stringify(summary) + '\n' : formatEnvironmentSummary(files[0], summary) + '\n');
    return;
  }
  const summary = summarizeHdr(image, sanitizeRadiance(image.data));
  process.stdout.write(
    json ? JSON.stringify(summary) + '\n' : formatHdrSummary(files[0], summary, image.header.colorCorrection) + '\n',
  );
}

/**
 * `relight ibl-report`: error against run time of the environment precompute on this machine's WebGPU adapter
 * (Dawn; a Safari-like device plus timestamp queries where the adapter has them). --quick: sample counts up to
 * 1024 and 32 probes, for CPU adapters; --base-size: the studio cube's face (default 256), small for tests;
 * --roughness-steps: roughness values of the lookup sweep (default 64 over [0, 1]; 9 with --quick).
 */
async function iblReportCommand(args: string[]): Promise<void> {
  let json = false,
    quick = false,
    probes: number | undefined,
    baseSize: number | undefined,
    roughnessSteps: number | undefined;
  const files: string[] = [];
  for (let i = 0; i < args.length; i++) {
    const a = args[i];
    if (a === '--json') json = true;
    else if (a === '--quick') quick = true;
    else if (a === '--probes' && i + 1 < args.length && probes === undefined) {
      probes = Number(args[++i]);
      if (!(Number.isInteger(probes) && probes >= 1 && probes <= 4096))
        throw new UsageError('relight: --probes takes an integer from 1 to 4096');
    } else if (a === '--base-size' && i + 1 < args.length && baseSize === undefined) {
      baseSize = Number(args[++i]);
      if (![16, 32, 64, 128, 256, 512, 1024].includes(baseSize))
        throw new UsageError('relight: --base-size takes a power of two from 16 to 1024');
    } else if (a === '--roughness-steps' && i + 1 < args.length && roughnessSteps === undefined) {
      roughnessSteps = Number(args[++i]);
      if (!(Number.isInteger(roughnessSteps) && roughnessSteps >= 2 && roughnessSteps <= 1024))
        throw new UsageError('relight: --roughness-steps takes an integer from 2 to 1024');
    } else if (a.startsWith('--')) throw new UsageError(USAGE);
    else files.push(a);
  }
  if (files.length !== 1) throw new UsageError(USAGE);
  const { createSafariLikeDevice, describeGpu } = await loadDawn('ibl-report');
  const image = await decodeEnvironmentFile(files[0]);
  const { iblReport, formatIblReport } = await import('../ibl/verification/ibl-report.ts');
  const { device } = await createSafariLikeDevice('relight ibl-report', { timestamps: true });
  try {
    const report = await iblReport(device, image, {
      probes: probes ?? (quick ? 32 : 64),
      ...(quick ? { sampleCounts: [64, 256, 1024], repeats: 1 } : {}),
      ...(baseSize ? { baseSize } : {}),
      // --quick also shortens the lookup sweep (9 roughness values), unless --roughness-steps says otherwise.
      ...(roughnessSteps ? { lookupSteps: roughnessSteps } : quick ? { lookupSteps: 9 } : {}),
      log: (line) => process.stderr.write(`${line}\n`),
    });
    const adapter = await describeGpu();
    process.stdout.write(
      json ? JSON.stringify({ file: files[0], adapter, ...report }) + '\n' : formatIblReport(report, adapter) + '\n',
    );
  } finally {
    device.destroy();
  }
}

/**
 * `relight render`: one still frame on this machine's WebGPU adapter (Dawn; SwiftShader without a GPU), written as an
 * 8-bit PNG. Reference mode stores its sRGB-domain values as they are.
 */
async function renderCommand(args: string[]): Promise<void> {
  const flags = new Map<string, string>();
  const files: string[] = [];
  const known = [
    '--environment-image',
    '--camera',
    '--size',
    '--mode',
    '--debug-view',
    '--environment-rotation',
    '--up-axis',
    '--background',
    '--out',
    '--exposure',
    '--intensity',
    '--tone-mapping',
    '--studio-size',
    '--reflectance',
    '--roughness',
    '--gbuffer',
    '--skybox-image',
  ];
  for (let i = 0; i < args.length; i++) {
    const a = args[i];
    if (a.startsWith('--')) {
      if (!known.includes(a) || i + 1 >= args.length || flags.has(a)) throw new UsageError(USAGE);
      flags.set(a, args[++i]);
    } else files.push(a);
  }
  const need = (f: string) => {
    const v = flags.get(f);
    if (v === undefined) throw new UsageError(`relight: render needs ${f}`);
    return v;
  };
  // The element's options, by their attribute's name, parsed as the element parses them.
  const { parseOption } = await import('../viewer/options.ts');
  const option = <K extends Parameters<typeof parseOption>[0]>(key: K, flag: string) => {
    try {
      return parseOption(key, flags.get(flag) ?? null, flag);
    } catch (e) {
      throw new UsageError(`relight: ${e instanceof Error ? e.message : String(e)}`);
    }
  };
  if (files.length !== 1) throw new UsageError(USAGE);
  const size = /^(\d{1,5})x(\d{1,5})$/.exec(need('--size'));
  const width = size ? Number(size[1]) : 0,
    height = size ? Number(size[2]) : 0;
  if (!size || width < 1 || height < 1 || width > 8192 || height > 8192)
    throw new UsageError('relight: --size takes WxH, each from 1 to 8192');
  const mode = option('mode', '--mode');
  if (flags.has('--reflectance') !== flags.has('--roughness'))
    throw new UsageError('relight: --reflectance and --roughness override the material together');
  let materialOverride: { reflectance: number; roughness: number } | null = null;
  if (flags.has('--reflectance')) {
    materialOverride = { reflectance: Number(flags.get('--reflectance')), roughness: Number(flags.get('--roughness')) };
    if (
      !(materialOverride.reflectance >= 0 && materialOverride.reflectance <= 1) ||
      !(materialOverride.roughness >= 0 && materialOverride.roughness <= 1)
    ) {
      throw new UsageError('relight: --reflectance and --roughness take numbers from 0 to 1');
    }
  }
  const exposure = option('exposure', '--exposure');
  const intensity = Number(flags.get('--intensity') ?? '1');
  const toneMap = option('toneMapping', '--tone-mapping');
  if (!(intensity >= 0 && intensity <= 1e6)) throw new UsageError('relight: --intensity takes a number from 0 to 1e6');
  const studioSize = Number(flags.get('--studio-size') ?? '256');
  if (![16, 32, 64, 128, 256, 512].includes(studioSize))
    throw new UsageError('relight: --studio-size takes a power of two from 16 to 512');
  if (
    mode === 'reference' &&
    ['--exposure', '--intensity', '--tone-mapping', '--studio-size'].some((f) => flags.has(f))
  ) {
    throw new UsageError(
      'relight: --exposure, --intensity, --tone-mapping and --studio-size apply to --mode studio (reference mode has no tone map)',
    );
  }
  const view = option('debugView', '--debug-view');
  const up = option('upAxis', '--up-axis');
  const rotation = option('environmentRotationDeg', '--environment-rotation');
  // A still's default background is white (a document's page), where the element's is transparent.
  const background = flags.has('--background') ? option('background', '--background') : ([1, 1, 1] as const);
  const { GBUFFER_HAS_DEPTH } = await import('../render/gbuffer-pass.ts');
  // A still is drawn at the layout asked: 'auto' would need the packed scene's colour bound (the element has it).
  const gbufferChoice = flags.has('--gbuffer') ? option('gbuffer', '--gbuffer') : 'precise';
  if (gbufferChoice === 'auto') throw new UsageError('relight: --gbuffer takes precise or compact for a still');
  const gbuffer: GBufferLayout = gbufferChoice;
  if (view === 'depth' && !GBUFFER_HAS_DEPTH[gbuffer])
    throw new UsageError(
      `relight: --debug-view depth needs --gbuffer precise (the ${gbuffer} G-buffer keeps no depth)`,
    );
  const out = need('--out');
  const { parseCamera } = await import('../render/camera.ts');
  const camera = parseCamera(need('--camera'), width, height);
  const { createSafariLikeDevice } = await loadDawn('render');
  const parsed = await parseSplatFile(files[0]);
  const { cloud } = parsed;
  if (cloud.kind === 'ref-gaussian') need('--mode');
  else if (flags.has('--mode') || flags.has('--gbuffer') || materialOverride)
    throw new UsageError(
      `relight: this scene (${cloud.kind}) has no material: --mode, --gbuffer, --reflectance and --roughness do not apply`,
    );
  // A skybox lights the scene too unless --environment-image names another (model-viewer's rule, as on the element).
  const skyboxPath = flags.get('--skybox-image');
  const envPath =
    (cloud.kind === 'ref-gaussian' || background === 'environment') && skyboxPath === undefined
      ? need('--environment-image')
      : (flags.get('--environment-image') ?? (cloud.kind === 'ref-gaussian' ? skyboxPath : undefined));

  const environment = envPath === undefined ? null : await decodeEnvironmentFile(envPath);
  const skybox = skyboxPath === undefined ? null : await decodeEnvironmentFile(skyboxPath);
  const { renderStill } = await import('../render/render-scene.ts');
  const { encode } = await import('fast-png');
  const { device } = await createSafariLikeDevice('relight render');
  try {
    const frame = await renderStill(device, cloud, environment, {
      camera,
      mode,
      materialOverride,
      exposureEv: exposure > 0 ? Math.log2(exposure) : -30,
      intensity,
      toneMap,
      studioBaseSize: studioSize,
      view,
      up: up === 'auto' ? (parsed.upAxis ?? guessUpAxis(cloud, { lean: parsed.upAxisLean }).axis) : up,
      envRotationDeg: rotation,
      background,
      gbuffer,
      skybox,
    });
    try {
      writeFileSync(out, encode({ width: frame.width, height: frame.height, data: frame.rgba, channels: 4 }));
    } catch (e) {
      throw new UsageError(
        `relight: cannot write "${out}": ${e instanceof Error ? e.message.split('\n')[0] : String(e)}`,
      );
    }
  } finally {
    device.destroy();
  }
}

class UsageError extends Error {}

// bin/relight.mjs asks it which Vulkan variables a GPU command's process must start with.
export { gpuEnv } from '../node/gpu-env.ts';

export async function main(argv: string[]): Promise<number> {
  const [command, ...rest] = argv;
  try {
    switch (command) {
      case 'inspect':
        await inspect(rest);
        return 0;
      case 'hdr':
        await hdr(rest);
        return 0;
      case 'ibl-report':
        await iblReportCommand(rest);
        return 0;
      case 'render':
        await renderCommand(rest);
        return 0;
      case 'convert':
        await (await import('./convert.ts')).convertCommand(rest, (m) => new UsageError(m));
        return 0;
      default:
        throw new UsageError(USAGE);
    }
  } catch (e) {
    if (e instanceof RelightError) {
      process.stderr.write(`relight: ${e.code}: ${e.message}\n`);
      return 2;
    }
    if (e instanceof UsageError || e instanceof MissingDawnError) {
      process.stderr.write(`${e.message}\n`);
      return 2;
    }
    throw e;
  }
}
