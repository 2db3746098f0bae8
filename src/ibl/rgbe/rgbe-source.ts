import { RelightError } from '../../errors.ts';
import { fetchSource, type ByteSource } from '../../util/byte-source.ts';
import { RgbeStreamDecoder, type RgbeDecodeOptions } from './rgbe-decoder.ts';
import type { RgbeImage } from './rgbe-image.ts';

export interface RgbeProgress {
  readonly loadedBytes: number;
  readonly totalBytes: number | null;
  /** Scanlines decoded so far, and how many the file has (null before the header is read). */
  readonly scanlines: number;
  readonly totalScanlines: number | null;
}

export interface RgbeSourceOptions extends Omit<RgbeDecodeOptions, 'totalBytes'> {
  readonly onProgress?: (p: RgbeProgress) => void;
  readonly signal?: AbortSignal;
  /** The fetch's credentials mode (fetch's default, same-origin, when absent). */
  readonly credentials?: RequestCredentials;
}

/**
 * Streams a byte source (a fetch body, a file stream, `chunksOf(bytes)`) through the incremental RGBE decoder,
 * stopping as soon as the last scanline is in (which also stops a fetch). Runs unchanged in a worker.
 */
export async function decodeRgbeSource(
  source: ByteSource,
  options: RgbeSourceOptions = {},
): Promise<RgbeImage & { sourceBytes: number }> {
  const { onProgress, signal, credentials: _credentials, ...decodeOptions } = options;
  const decoder = new RgbeStreamDecoder({
    ...decodeOptions,
    ...(source.totalBytes !== null ? { totalBytes: source.totalBytes } : {}),
  });
  const aborted = () => new RelightError('aborted', 'load cancelled by a newer request');
  let loaded = 0;
  for await (const chunk of source.chunks) {
    if (signal?.aborted) throw aborted();
    loaded += chunk.length;
    decoder.push(chunk);
    onProgress?.({
      loadedBytes: loaded,
      totalBytes: source.totalBytes,
      scanlines: decoder.scanlinesDecoded,
      totalScanlines: decoder.header?.scanlines ?? null,
    });
    if (decoder.done) break;
  }
  if (signal?.aborted) throw aborted();
  return { ...decoder.finish(), sourceBytes: loaded };
}

/** Fetches and decodes a `.hdr` URL, streaming. */
export async function fetchRgbe(
  url: string,
  options: RgbeSourceOptions = {},
): Promise<RgbeImage & { sourceBytes: number }> {
  const source = await fetchSource(url, {
    ...(options.signal ? { signal: options.signal } : {}),
    ...(options.credentials ? { credentials: options.credentials } : {}),
  });
  return decodeRgbeSource(source, options);
}
