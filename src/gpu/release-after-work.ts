/**
 * Destroys scratch resources once the work submitted so far is done. WebGPU allows destroy() right after submit,
 * but on the harness's Dawn + SwiftShader a long compute pass read a destroyed uniform buffer's memory after it
 * was reused (negative GGX weights in a pass running for seconds), so scratch is only let go when the
 * queue says the work that uses it has finished.
 */
export function releaseAfterSubmittedWork(device: GPUDevice, resources: readonly { destroy(): void }[]): void {
  if (resources.length === 0) return;
  device.queue.onSubmittedWorkDone().then(
    () => resources.forEach((r) => r.destroy()),
    () => {}, // device lost: everything is gone anyway
  );
}
