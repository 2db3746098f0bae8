import { createReadStream, statSync } from 'node:fs';
import { RelightError } from '../errors.ts';
import { parseSource } from '../loader/load-pipeline.ts';
import { formatSceneSummary, summarizeScene } from '../loader/inspect.ts';

const USAGE = `usage: relight inspect <file.ply> [--json]`;

/** Streams a PLY from disk through the same incremental parser the worker uses. */
async function parsePlyFile(path: string) {
  let size: number;
  try {
    const st = statSync(path);
    if (!st.isFile()) throw new Error('not a file');
    size = st.size;
  } catch {
    throw new RelightError('fetch-failed', `cannot read "${path}": no such file`);
  }
  const stream = createReadStream(path, { highWaterMark: 1 << 20 });
  try {
    return await parseSource({ totalBytes: size, chunks: stream as AsyncIterable<Uint8Array> }, {});
  } finally {
    stream.destroy();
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

class UsageError extends Error {}

export async function main(argv: string[]): Promise<number> {
  const [command, ...rest] = argv;
  try {
    switch (command) {
      case 'inspect':
        await inspect(rest);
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
