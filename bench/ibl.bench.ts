// Environment precompute: error against run time of both profiles and the BRDF LUT (src/ibl/verification/ibl-report.ts), on a
// few bundled maps, on the machine's WebGPU adapter through Dawn (timestamp queries where it has them).
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { createSafariLikeDevice, describeGpu } from '../src/node/dawn-node.ts';
import { decodeRgbe } from '../src/ibl/rgbe/rgbe-decoder.ts';
import { formatIblReport, iblReport, type IblReport } from '../src/ibl/verification/ibl-report.ts';

export interface IblBenchOptions {
  readonly root: string;
  /** Bundled maps (public/hdri/<name>.hdr). */
  readonly maps: readonly string[];
  /** CPU adapters: fewer sample counts and probes, one repeat. */
  readonly quick: boolean;
}

export async function runIblBench(
  options: IblBenchOptions,
): Promise<{ markdown: string; json: { adapter: string; reports: Record<string, IblReport> } }> {
  const { device } = await createSafariLikeDevice('bench ibl', { timestamps: true });
  const adapter = await describeGpu();
  const parts: string[] = [];
  const reports: Record<string, IblReport> = {};
  try {
    for (const name of options.maps) {
      const image = decodeRgbe(new Uint8Array(readFileSync(join(options.root, 'public/hdri', `${name}.hdr`))));
      const report = await iblReport(device, image, {
        ...(options.quick ? { sampleCounts: [64, 256, 1024], probes: 32, repeats: 1 } : { repeats: 5 }),
        log: (line) => process.stderr.write(`${name}: ${line}\n`),
      });
      reports[name] = report;
      parts.push(`### ${name}.hdr\n\n${formatIblReport(report, adapter)}`);
    }
  } finally {
    device.destroy();
  }
  return { markdown: parts.join('\n\n'), json: { adapter, reports } };
}
