// Page script for tests/browser/webgpu-reachable.test.ts. Exposes
// window.webgpuSmoke; the test calls it through page.evaluate.
// Devices are Safari-like: no requiredFeatures, no requiredLimits.

import {
  adapterInfoOf,
  runSmokeKernel,
  safariLikeDeviceDescriptor,
  safariLikeProblems,
  type AdapterInfo,
  type SmokeValues,
} from '../../gpu/webgpu-common.ts';

export interface SmokeComputeResult {
  adapterInfo: AdapterInfo;
  adapterFeatures: string[];
  deviceFeatures: string[];
  maxColorAttachmentBytesPerSample: number;
  /** From safariLikeProblems(); empty when the device is Safari-like. */
  problems: string[];
  values: SmokeValues;
}

export interface SmokeCanvasResult {
  format: GPUTextureFormat;
  width: number;
  height: number;
}

export interface WebgpuSmokeApi {
  compute(): Promise<SmokeComputeResult>;
  /** Draws magenta on the left half and blue on the right half of #c. */
  drawCanvas(): Promise<SmokeCanvasResult>;
}

declare global {
  interface Window {
    webgpuSmoke?: WebgpuSmokeApi;
  }
}

async function getDevice(label: string): Promise<{ adapter: GPUAdapter; device: GPUDevice }> {
  if (!navigator.gpu) throw new Error(`navigator.gpu is missing (isSecureContext=${isSecureContext})`);
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) throw new Error('navigator.gpu.requestAdapter() returned null');
  const device = await adapter.requestDevice(safariLikeDeviceDescriptor(label));
  device.addEventListener('uncapturederror', (ev) =>
    console.error(`[${label}] uncaptured WebGPU error: ${(ev as GPUUncapturedErrorEvent).error.message}`),
  );
  return { adapter, device };
}

const HALVES_WGSL = /* wgsl */ `
@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
  // One triangle covering the whole viewport.
  let p = array(vec2f(-1.0, -1.0), vec2f(3.0, -1.0), vec2f(-1.0, 3.0));
  return vec4f(p[i], 0.0, 1.0);
}
struct U { halfWidth: f32 }
@group(0) @binding(0) var<uniform> u: U;
@fragment fn fs(@builtin(position) pos: vec4f) -> @location(0) vec4f {
  if (pos.x < u.halfWidth) { return vec4f(1.0, 0.0, 1.0, 1.0); }
  return vec4f(0.0, 0.0, 1.0, 1.0);
}
`;

const api: WebgpuSmokeApi = {
  async compute() {
    const { adapter, device } = await getDevice('webgpu-smoke compute');
    try {
      return {
        adapterInfo: adapterInfoOf(adapter),
        adapterFeatures: [...adapter.features].sort(),
        deviceFeatures: [...device.features].sort(),
        maxColorAttachmentBytesPerSample: device.limits.maxColorAttachmentBytesPerSample,
        problems: safariLikeProblems(device),
        values: await runSmokeKernel(device),
      };
    } finally {
      device.destroy();
    }
  },

  async drawCanvas() {
    const { device } = await getDevice('webgpu-smoke canvas');
    const canvas = document.getElementById('c');
    if (!(canvas instanceof HTMLCanvasElement)) throw new Error('#c is not a canvas');
    const ctx = canvas.getContext('webgpu');
    if (!ctx) throw new Error("canvas.getContext('webgpu') returned null");
    const format = navigator.gpu.getPreferredCanvasFormat();
    ctx.configure({ device, format, alphaMode: 'opaque' });
    const module = device.createShaderModule({ code: HALVES_WGSL });
    const pipeline = device.createRenderPipeline({
      layout: 'auto',
      vertex: { module, entryPoint: 'vs' },
      fragment: { module, entryPoint: 'fs', targets: [{ format }] },
    });
    const ubo = device.createBuffer({ size: 16, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    device.queue.writeBuffer(ubo, 0, new Float32Array([canvas.width / 2, 0, 0, 0]));
    const bindGroup = device.createBindGroup({
      layout: pipeline.getBindGroupLayout(0),
      entries: [{ binding: 0, resource: { buffer: ubo } }],
    });
    device.pushErrorScope('validation');
    const enc = device.createCommandEncoder();
    const pass = enc.beginRenderPass({
      colorAttachments: [
        {
          view: ctx.getCurrentTexture().createView(),
          loadOp: 'clear',
          storeOp: 'store',
          clearValue: { r: 0, g: 1, b: 0, a: 1 },
        },
      ],
    });
    pass.setPipeline(pipeline);
    pass.setBindGroup(0, bindGroup);
    pass.draw(3);
    pass.end();
    device.queue.submit([enc.finish()]);
    const err = await device.popErrorScope();
    if (err) throw new Error(`validation error while drawing: ${err.message}`);
    await device.queue.onSubmittedWorkDone();
    // Let the compositor present the frame before the test screenshots it.
    await new Promise<void>((r) => requestAnimationFrame(() => requestAnimationFrame(() => r())));
    return { format, width: canvas.width, height: canvas.height };
  },
};

window.webgpuSmoke = api;
