import { RelightError } from '../../src/errors.ts';
import { readSplatSource } from '../../src/loader/formats/read-source.ts';
import { DEFAULT_MAX_SPLATS } from '../../src/loader/ply-parser.ts';
import { SplatCloudBuilder, type SplatCloud } from '../../src/loader/splat-cloud.ts';
import { runLoadPipeline } from '../../src/loader/load-pipeline.ts';
import { decodeEnvironmentBytes } from '../../src/ibl/environment-decode.ts';
import { DEFAULT_MAX_RGBE_PIXELS } from '../../src/ibl/rgbe/rgbe-decoder.ts';
import { decodeRgbeSource } from '../../src/ibl/rgbe/rgbe-source.ts';
import { chunksOf } from '../../src/util/byte-source.ts';
import type { FileSet } from './corpus.ts';
import {
  EXR_MUTATIONS,
  GAINMAP_MUTATIONS,
  GLB_MUTATIONS,
  GLTF_MUTATIONS,
  LDR_MUTATIONS,
  PLY_ASCII_MUTATIONS,
  PLY_MUTATIONS,
  RGBE_MUTATIONS,
  SOG_META_MUTATIONS,
  SOG_ZIP_MUTATIONS,
  SPLAT_MUTATIONS,
  SPZ_MUTATIONS,
  type StructuralMutation,
} from './mutate-structure.ts';
import { checkImage, checkScene, cloudBytes } from './oracle.ts';
import type { Prng } from './prng.ts';

/** What one accepted input decoded to. */
export interface Decoded {
  /** Bytes of the decoded arrays (the scene's or the picture's), what the memory bound scales with. */
  readonly decodedBytes: number;
  /** The first invariant the result breaks, or null. */
  readonly violation: string | null;
}

/** One entry point a page's bytes reach, with the seeds and mutations aimed at it. */
export interface FuzzTarget {
  readonly name: string;
  readonly description: string;
  readonly structural: readonly StructuralMutation[];
  /** Decodes the input as a page would have it decoded; `rng` picks how the bytes arrive (chunking, size known). */
  decode(set: FileSet, rng: Prng): Promise<Decoded>;
}

const cloudSink = (map: ConstructorParameters<typeof SplatCloudBuilder>[0], n: number | null) =>
  new SplatCloudBuilder(map, n);

/** Where a multi-file asset's siblings are "served" from, to resolve URIs as the worker's resolver does. */
const ASSET_BASE = 'https://assets.fuzz.invalid/scene/';

/** The worker's sibling resolver, over the input's files: the asset's own origin only, a missing file a 404. */
function resolverOf(set: FileSet): (uri: string) => Promise<Uint8Array> {
  return async (uri) => {
    let url: URL;
    try {
      url = new URL(uri, ASSET_BASE);
    } catch {
      throw new RelightError('format-missing-resource', `the asset names "${uri}", which is not a URL`);
    }
    if (url.origin !== new URL(ASSET_BASE).origin) {
      throw new RelightError('format-missing-resource', `the asset names "${uri}" on another origin`);
    }
    const name = decodeURIComponent(url.pathname.slice(new URL(ASSET_BASE).pathname.length));
    const bytes = set.files.get(name);
    if (!bytes) throw new RelightError('fetch-failed', `cannot fetch ${url.href}: HTTP 404`);
    return bytes.slice();
  };
}

/** How the bytes arrive: whole, in 64 kB or 4 kB chunks, or in odd small ones; with the size known or not. */
function arrival(rng: Prng, bytes: Uint8Array) {
  const chunk = rng.pick([Math.max(1, bytes.length), 65536, 4096, 1 + rng.int(997)]);
  const known = rng.chance(0.75);
  return { totalBytes: known ? bytes.length : null, chunks: chunksOf(bytes, chunk) };
}

async function decodeScene(set: FileSet, rng: Prng): Promise<Decoded> {
  const bytes = set.files.get(set.main)!;
  // Mostly the default budget; now and then a page's small one, which every reader must honour.
  const maxSplats = rng.chance(0.9) ? DEFAULT_MAX_SPLATS : rng.pick([1, 50, 200]);
  const resolve = set.files.size > 1 ? resolverOf(set) : undefined;
  const options = { maxSplats, ...(resolve ? { resolve } : {}) };
  const result = await readSplatSource<SplatCloud>(arrival(rng, bytes), cloudSink, options);
  const violation = checkScene(result, maxSplats);
  if (violation) return { decodedBytes: cloudBytes(result.cloud), violation };
  // The worker's own path for the same bytes (pack while parsing, up axis, Morton order) must agree on the count.
  const pipeline = await runLoadPipeline(arrival(rng, bytes), options);
  const packedViolation =
    pipeline.packed.count === result.cloud.count
      ? null
      : `the load pipeline packed ${pipeline.packed.count} splats, the reader decoded ${result.cloud.count}`;
  return { decodedBytes: cloudBytes(result.cloud), violation: packedViolation };
}

const maxPixelsFor = (rng: Prng): number => (rng.chance(0.9) ? DEFAULT_MAX_RGBE_PIXELS : rng.pick([1, 64, 512]));

async function decodeRgbe(set: FileSet, rng: Prng): Promise<Decoded> {
  const bytes = set.files.get(set.main)!;
  const maxPixels = maxPixelsFor(rng);
  const image = await decodeRgbeSource(arrival(rng, bytes), { maxPixels });
  return { decodedBytes: image.data.byteLength, violation: checkImage(image, maxPixels) };
}

async function decodeEnvironment(set: FileSet, rng: Prng): Promise<Decoded> {
  const bytes = set.files.get(set.main)!;
  const maxPixels = maxPixelsFor(rng);
  const image = await decodeEnvironmentBytes(bytes.slice(), { maxPixels });
  return { decodedBytes: image.data.byteLength, violation: checkImage(image, maxPixels) };
}

export const FUZZ_TARGETS: readonly FuzzTarget[] = [
  {
    name: 'ply-binary',
    description: 'PLY, binary (either endian, float and double, 3DGS, 2DGS, Ref-Gaussian)',
    structural: PLY_MUTATIONS,
    decode: decodeScene,
  },
  { name: 'ply-ascii', description: 'PLY, ASCII', structural: PLY_ASCII_MUTATIONS, decode: decodeScene },
  {
    name: 'rgbe',
    description: 'Radiance RGBE .hdr (new and old RLE, flat), streamed',
    structural: RGBE_MUTATIONS,
    decode: decodeRgbe,
  },
  { name: 'compressed-ply', description: 'PlayCanvas compressed PLY', structural: PLY_MUTATIONS, decode: decodeScene },
  {
    name: 'spz',
    description: 'SPZ 2 and 3 (gzip) and 4 (zstd streams)',
    structural: SPZ_MUTATIONS,
    decode: decodeScene,
  },
  { name: 'splat', description: '.splat (antimatter15)', structural: SPLAT_MUTATIONS, decode: decodeScene },
  { name: 'sog', description: 'SOG, the .sog zip', structural: SOG_ZIP_MUTATIONS, decode: decodeScene },
  {
    name: 'sog-meta',
    description: 'SOG, meta.json with its WebP images beside it',
    structural: SOG_META_MUTATIONS,
    decode: decodeScene,
  },
  {
    name: 'glb',
    description: 'glTF .glb: KHR_gaussian_splatting, meshopt, quantised accessors, its SPZ',
    structural: GLB_MUTATIONS,
    decode: decodeScene,
  },
  {
    name: 'gltf',
    description: 'glTF .gltf: data-URI and external buffers',
    structural: GLTF_MUTATIONS,
    decode: decodeScene,
  },
  {
    name: 'compact',
    description: 'the compact relightable glTF (RELIGHT_gaussian_splatting_material)',
    structural: GLB_MUTATIONS,
    decode: decodeScene,
  },
  {
    name: 'exr',
    description: 'OpenEXR (none, RLE, ZIPS, ZIP, PIZ; half and float)',
    structural: EXR_MUTATIONS,
    decode: decodeEnvironment,
  },
  {
    name: 'gainmap',
    description: 'gain-map JPEG (UltraHDR / Adobe)',
    structural: GAINMAP_MUTATIONS,
    decode: decodeEnvironment,
  },
  {
    name: 'ldr',
    description: 'PNG, JPEG and WebP photos through their Node decoders',
    structural: LDR_MUTATIONS,
    decode: decodeEnvironment,
  },
];

export function targetNamed(name: string): FuzzTarget {
  const t = FUZZ_TARGETS.find((x) => x.name === name);
  if (!t) throw new Error(`no fuzz target "${name}"; targets: ${FUZZ_TARGETS.map((x) => x.name).join(', ')}`);
  return t;
}
