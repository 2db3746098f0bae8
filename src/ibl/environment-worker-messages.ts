import type { RelightErrorCode } from '../errors.ts';
import type { DecodedEnvironment, EnvironmentDecodeOptions } from './environment-decode.ts';

/** Page → environment worker: decode a URL (absolute) or bytes (copied, never transferred), or stop one. */
export type ToEnvironmentWorker =
  | {
      readonly type: 'decode';
      readonly id: number;
      readonly source: { readonly url: string } | { readonly bytes: Uint8Array };
      readonly options: Omit<EnvironmentDecodeOptions, 'signal'>;
    }
  | { readonly type: 'cancel'; readonly id: number };

/** Environment worker → page: the image (its pixel buffer transferred) or the error's code and message. */
export type FromEnvironmentWorker =
  | { readonly type: 'decoded'; readonly id: number; readonly image: DecodedEnvironment }
  | { readonly type: 'failed'; readonly id: number; readonly code: RelightErrorCode; readonly message: string };
