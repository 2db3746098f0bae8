import { createReadStream, statSync, writeFileSync } from 'node:fs';
import { RelightError } from '../errors.ts';
import { parseSource, type ByteSource } from '../loader/load-pipeline.ts';
import { formatSceneSummary, summarizeScene } from '../loader/inspect.ts';
import { decodeRgbeSource } from '../ibl/rgbe-source.ts';
import { encodePfm } from '../ibl/rgbe-pfm.ts';
import { sanitizeRadiance } from '../ibl/rgbe-sanitize.ts';
import { formatHdrSummary, summarizeHdr } from '../ibl/rgbe-summary.ts';

const USAGE = `usage: relight inspect <file.ply> [--json]
       relight hdr <file.hdr> [--json] [--pfm out.pfm]`;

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

/** Streams a PLY from disk through the same incremental parser the worker uses. */
async function parsePlyFile(path: string) {
  const source = fileSource(path);
  try {
    return await parseSource(source, {});
  } finally {
    source.close();
  }
}

async function inspect(args: string[]): Promise<void> {
  const json = args.includes('--json');
  const files = args.filter((a) => !a.startsWith('--'));
  const unknown = args.filter((a) => a.startsWith('--') && a !== '--json');
  if (files.length !== 1 || unknown.length > 0) throw new UsageError(USAGE);
  const { header, cloud } = await parsePlyFile(files[0]);
  const summary = summarizeScene(header, cloud);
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
  const image = await decodeHdrFile(files[0]);
  if (pfm !== null) {
    // After orientation and exposure, before sanitising: what the decoder produced.
    try {
      writeFileSync(pfm, encodePfm(image));
    } catch (e) {
      throw new UsageError(`relight: cannot write "${pfm}": ${e instanceof Error ? e.message.split('\n')[0] : String(e)}`);
    }
  }
  const summary = summarizeHdr(image, sanitizeRadiance(image.data));
  process.stdout.write(
    json ? JSON.stringify(summary) + '\n' : formatHdrSummary(files[0], summary, image.header.colorCorrection) + '\n',
  );
}

class UsageError extends Error {}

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
      default:
        throw new UsageError(USAGE);
    }
  } catch (e) {
    if (e instanceof RelightError) {
      process.stderr.write(`relight: ${e.code}: ${e.message}\n`);
      return 2;
    }
    if (e instanceof UsageError) {
      process.stderr.write(`${e.message}\n`);
      return 2;
    }
    throw e;
  }
}
