/** Records one fullscreen-triangle draw into `target` (cleared first): the tail every fullscreen pass shares. */
export function drawFullscreen(
  encoder: GPUCommandEncoder,
  label: string,
  target: GPUTextureView,
  pipeline: GPURenderPipeline,
  bindGroup: GPUBindGroup,
  timestampWrites?: GPURenderPassTimestampWrites,
): void {
  const pass = encoder.beginRenderPass({
    label,
    ...(timestampWrites ? { timestampWrites } : {}),
    colorAttachments: [{ view: target, loadOp: 'clear', storeOp: 'store', clearValue: { r: 0, g: 0, b: 0, a: 0 } }],
  });
  pass.setPipeline(pipeline);
  pass.setBindGroup(0, bindGroup);
  pass.draw(3);
  pass.end();
}
