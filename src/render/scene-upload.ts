import type { SplatCloud } from '../loader/splat-cloud.ts';
import { packSplats } from '../loader/splat-packing.ts';
import { DepthSorter } from '../loader/depth-sort.ts';
import { SplatBuffers } from './splat-buffers.ts';
import { SURFEL_NEAR } from './gbuffer-pass.ts';
import { cameraMatrices, type PinholeCamera } from './camera.ts';

/**
 * A still frame's scene on the GPU: packed, uploaded, and precise-sorted back to front for `camera` on this thread
 * (the viewer sorts in the loader worker instead; a still has one view). The caller destroys `splats`.
 */
export function uploadSortedScene(
  device: GPUDevice,
  cloud: SplatCloud,
  camera: PinholeCamera,
): { splats: SplatBuffers; visible: number } {
  const packed = packSplats(cloud);
  const splats = new SplatBuffers(device, {
    kind: packed.kind,
    count: packed.count,
    shDegree: packed.shDegree,
    quantization: packed.quantization,
    records: packed.streams.records.data,
    shRest: packed.streams.shRest?.data ?? null,
  });
  const order = new Uint32Array(packed.count);
  const { visible } = new DepthSorter(packed.streams.centers.data).sort(
    cameraMatrices(camera, 0.01, 1e4).view,
    'precise',
    order,
    SURFEL_NEAR,
  );
  splats.setOrder(order, visible);
  return { splats, visible };
}
