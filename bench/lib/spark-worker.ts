// @sparkjsdev/spark's worker, run in-process: the worker script (the string the package turns into a blob Worker)
// and its WASM module (base64 in the same file) are taken from the package's shipped module and run on a stand-in for
// the worker scope; calls are its RPC messages, as its `SplatWorker.call` posts them. Used by the sort bench
// (`sortSplats32`) and the loader bench (`loadPackedSplats`). Nothing of the package is bundled into ours; it is a
// devDependency.
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';

interface Listener {
  (event: { data: Record<string, unknown> }): void;
}

export interface SparkWorker {
  readonly version: string;
  /** One RPC on the worker, as Spark's `SplatWorker.call` makes it. */
  call(name: string, args: Record<string, unknown>): Promise<Record<string, unknown>>;
}

/** Spark's worker script and WASM module from the shipped file, on a stand-in worker scope; null when unavailable. */
export async function startSparkWorker(): Promise<SparkWorker | null> {
  // From this file, or from the working directory when this runs bundled outside the repo (the memory probe).
  let entry: string | null = null;
  for (const base of [import.meta.url, join(process.cwd(), 'package.json')]) {
    try {
      entry = createRequire(base).resolve('@sparkjsdev/spark');
      break;
    } catch {
      // try the next base
    }
  }
  if (!entry) return null;
  const dir = dirname(entry);
  const text = readFileSync(join(dir, 'spark.module.js'), 'utf8');
  const start = text.indexOf('var jsContent = "');
  // A string literal holds no raw newline, so the first `";` + newline after its start ends it.
  const end = start < 0 ? -1 : text.indexOf('";\n', start);
  const wasm =
    /var spark_rs_bg_default = \(typeof atob === "function" \? toUint8 : base64ToUint8\)\("([A-Za-z0-9+/=]+)"\)/.exec(
      text,
    )?.[1];
  if (start < 0 || end < 0 || !wasm || !text.includes('sortSplats32')) return null;
  const workerScript = new Function(`return ${text.slice(start + 'var jsContent = '.length, end + 1)};`)() as string;
  const pkg = JSON.parse(readFileSync(join(dir, '..', 'package.json'), 'utf8')) as { version: string };

  const listeners = new Set<Listener>();
  const replies = new Map<number, (data: Record<string, unknown>) => void>();
  const scope = {
    addEventListener: (_type: string, fn: Listener) => listeners.add(fn),
    removeEventListener: (_type: string, fn: Listener) => listeners.delete(fn),
    // Status messages (load progress) carry no result; only the final reply settles a call.
    postMessage: (data: Record<string, unknown>) => {
      if (data.status === undefined) replies.get(data.id as number)?.(data);
    },
  };
  new Function('self', workerScript)(scope);
  const send = (data: Record<string, unknown>) => {
    for (const fn of [...listeners]) fn({ data });
  };
  send({ name: 'init-wasm', module: await WebAssembly.compile(Buffer.from(wasm, 'base64')) });
  let nextId = 1;
  return {
    version: pkg.version,
    call: (name, args) =>
      new Promise((resolve, reject) => {
        const id = nextId++;
        replies.set(id, (data) => {
          replies.delete(id);
          if (data.error !== undefined) reject(new Error(`Spark worker ${name}: ${String(data.error)}`));
          else resolve(data.result as Record<string, unknown>);
        });
        send({ id, name, args });
      }),
  };
}
