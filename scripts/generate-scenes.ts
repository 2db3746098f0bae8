/**
 * Deterministic generator of the built-in Ref-Gaussian test scenes.
 *
 *   npm run scenes                # writes public/scenes/{spheres,chrome-sphere,product}.ply
 *   npm run scenes -- --out DIR   # writes into DIR instead
 *   npm run scenes -- --describe  # also prints the JSON scene descriptions
 *
 * Files are binary little-endian PLYs with the 281 float32 Ref-Gaussian vertex properties, holding
 * pre-activation values exactly as a trained model stores them (see scripts/scenes/scene.ts).
 * The same bytes come out on every run (seeded PRNG, no clock or environment input).
 */
import { createHash } from 'node:crypto';
import { mkdir, rename, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { SCENES, encodePly } from './scenes/index.ts';

export * from './scenes/index.ts';

export interface GeneratedScene {
  readonly name: string;
  /** Absolute path of the written file. */
  readonly path: string;
  readonly splats: number;
  readonly bytes: number;
  /** Hex SHA-256 of the file contents. */
  readonly sha256: string;
}

/** Default output folder: <repo>/public/scenes. */
export const DEFAULT_OUT_DIR = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', 'public', 'scenes');

/** Builds every scene and writes `<outDir>/<name>.ply` (atomically: temp file + rename). */
export async function generateScenes(outDir: string = DEFAULT_OUT_DIR): Promise<GeneratedScene[]> {
  const dir = path.resolve(outDir);
  await mkdir(dir, { recursive: true });
  const results: GeneratedScene[] = [];
  for (const entry of SCENES) {
    const scene = entry.build();
    const bytes = encodePly(scene);
    const file = path.join(dir, entry.file);
    const tmp = `${file}.${process.pid}.tmp`;
    await writeFile(tmp, bytes);
    await rename(tmp, file);
    results.push({
      name: entry.name,
      path: file,
      splats: scene.description.splats,
      bytes: bytes.length,
      sha256: createHash('sha256').update(bytes).digest('hex'),
    });
  }
  return results;
}

function parseArgs(argv: readonly string[]): { out: string; describe: boolean } {
  let out = DEFAULT_OUT_DIR;
  let describe = false;
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--out') {
      const v = argv[++i];
      if (!v) throw new Error('--out needs a directory');
      out = path.resolve(process.cwd(), v);
    } else if (a.startsWith('--out=')) {
      out = path.resolve(process.cwd(), a.slice('--out='.length));
    } else if (a === '--describe') {
      describe = true;
    } else if (a === '--help' || a === '-h') {
      console.log('usage: node --import tsx scripts/generate-scenes.ts [--out DIR] [--describe]');
      process.exit(0);
    } else {
      throw new Error(`unknown argument ${a}`);
    }
  }
  return { out, describe };
}

async function main(): Promise<void> {
  const { out, describe } = parseArgs(process.argv.slice(2));
  const t0 = performance.now();
  const results = await generateScenes(out);
  const ms = performance.now() - t0;
  for (const r of results) {
    const rel = path.relative(process.cwd(), r.path) || r.path;
    console.log(
      `${rel.padEnd(32)} ${String(r.splats).padStart(6)} splats  ${(r.bytes / 1e6).toFixed(2).padStart(6)} MB  sha256 ${r.sha256.slice(0, 16)}`,
    );
  }
  console.log(`generated ${results.length} scenes in ${(ms / 1000).toFixed(2)} s`);
  if (describe) {
    const { describeScenes } = await import('./scenes/index.ts');
    console.log(JSON.stringify(describeScenes(), null, 2));
  }
}

if (process.argv[1] && import.meta.url === pathToFileURL(path.resolve(process.argv[1])).href) {
  main().catch((err: unknown) => {
    console.error(err instanceof Error ? err.message : err);
    process.exit(1);
  });
}
