/** One stage to time: a compute pass, or a span of passes sharing one `timestampWrites`. */
export interface TimedStage {
  readonly name: string;
  /** Compute and render passes take the same timestampWrites shape. */
  encode(
    encoder: GPUCommandEncoder,
    timestampWrites?: GPUComputePassTimestampWrites & GPURenderPassTimestampWrites,
  ): void;
}

export type TimingMethod = 'timestamp-query' | 'wall-clock';

export interface StageTimes {
  readonly method: TimingMethod;
  /** Median over the repeats, per stage, in milliseconds (same order as the stages). */
  readonly ms: readonly number[];
}

const median = (xs: number[]) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : 0.5 * (s[s.length / 2 - 1] + s[s.length / 2]);
};

/**
 * GPU time of separately recorded stages (each one compute pass, or a span of passes that takes the begin/end
 * writes of one `timestampWrites`). With 'timestamp-query' on the device every stage is timed by the GPU itself in
 * one submission; without it each stage is submitted alone and timed on the CPU from submit to
 * `onSubmittedWorkDone`, which adds the submit and wake-up latency to every stage (bench/README.md, ibl).
 */
export async function timeStages(device: GPUDevice, stages: readonly TimedStage[], repeats = 3): Promise<StageTimes> {
  const runs: number[][] = stages.map(() => []);
  if (device.features.has('timestamp-query')) {
    const count = 2 * stages.length;
    const querySet = device.createQuerySet({ label: 'timeStages.querySet', type: 'timestamp', count });
    const resolve = device.createBuffer({
      label: 'timeStages.resolve',
      size: count * 8,
      usage: GPUBufferUsage.QUERY_RESOLVE | GPUBufferUsage.COPY_SRC,
    });
    const read = device.createBuffer({
      label: 'timeStages.read',
      size: count * 8,
      usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
    });
    try {
      for (let r = 0; r < repeats; r++) {
        const encoder = device.createCommandEncoder({ label: 'timeStages.encoder' });
        stages.forEach((s, i) =>
          s.encode(encoder, { querySet, beginningOfPassWriteIndex: 2 * i, endOfPassWriteIndex: 2 * i + 1 }),
        );
        encoder.resolveQuerySet(querySet, 0, count, resolve, 0);
        encoder.copyBufferToBuffer(resolve, 0, read, 0, count * 8);
        device.queue.submit([encoder.finish()]);
        await read.mapAsync(GPUMapMode.READ);
        const t = new BigUint64Array(read.getMappedRange().slice(0));
        read.unmap();
        stages.forEach((_, i) => runs[i].push(t[2 * i + 1] > t[2 * i] ? Number(t[2 * i + 1] - t[2 * i]) / 1e6 : 0));
      }
    } finally {
      querySet.destroy();
      resolve.destroy();
      read.destroy();
    }
    return { method: 'timestamp-query', ms: runs.map(median) };
  }
  for (let r = 0; r < repeats; r++) {
    for (const [i, s] of stages.entries()) {
      await device.queue.onSubmittedWorkDone();
      const encoder = device.createCommandEncoder({ label: `timeStages.${s.name}` });
      s.encode(encoder);
      const t0 = performance.now();
      device.queue.submit([encoder.finish()]);
      await device.queue.onSubmittedWorkDone();
      runs[i].push(performance.now() - t0);
    }
  }
  return { method: 'wall-clock', ms: runs.map(median) };
}
