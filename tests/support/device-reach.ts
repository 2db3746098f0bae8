// Which device every WebGPU object a test's code made belongs to, and whether an object graph still reaches one of
// a lost device's objects: the proof that a viewer let go of everything on its old device after a loss (issue 18).
// Test-only: nothing under src/ imports it.

export interface DeviceOwnership {
  /** The device that made `object` (a buffer, texture, view, bind group, pipeline, sampler, …), if one did. */
  deviceOf(object: object): GPUDevice | undefined;
  /**
   * Paths (from `root`, through own properties, array items, Map and Set entries) to objects made by `device`, or
   * `device` itself; empty when none is reachable. Closures are not walked: what only a pending callback holds is
   * not state the viewer keeps.
   */
  reachable(root: object, device: GPUDevice, limit?: number): string[];
  uninstall(): void;
}

/** Wraps every create* method of `deviceProto` (and GPUTexture's createView once seen) to remember the maker. */
export function trackDeviceOwnership(deviceProto: object): DeviceOwnership {
  const owner = new WeakMap<object, GPUDevice>();
  const restores: (() => void)[] = [];
  const patched = new WeakSet<object>();

  const patch = (proto: object, name: string, ownerOf: (self: object) => GPUDevice | undefined): void => {
    const own = Object.getOwnPropertyDescriptor(proto, name);
    const orig = (proto as Record<string, unknown>)[name];
    if (typeof orig !== 'function') return;
    const wrapped = function (this: object, ...args: unknown[]) {
      const made = (orig as (...a: unknown[]) => unknown).apply(this, args);
      const device = ownerOf(this);
      const remember = (o: unknown) => {
        if (!device || typeof o !== 'object' || o === null) return;
        owner.set(o, device);
        const p = Object.getPrototypeOf(o) as object;
        if (typeof (o as { createView?: unknown }).createView === 'function' && !patched.has(p)) {
          patched.add(p);
          patch(p, 'createView', (texture) => owner.get(texture));
        }
      };
      if (made instanceof Promise) return made.then((o: unknown) => (remember(o), o));
      remember(made);
      return made;
    };
    Object.defineProperty(proto, name, { value: wrapped, writable: true, configurable: true });
    restores.push(() => {
      if (own) Object.defineProperty(proto, name, own);
      else delete (proto as Record<string, unknown>)[name];
    });
  };

  for (
    let proto: object | null = deviceProto;
    proto && proto !== Object.prototype;
    proto = Object.getPrototypeOf(proto)
  )
    for (const name of Object.getOwnPropertyNames(proto))
      if (name.startsWith('create')) patch(proto, name, (self) => self as GPUDevice);

  return {
    deviceOf: (object) => owner.get(object),
    reachable(root, device, limit = 200_000) {
      const seen = new Set<object>();
      const found: string[] = [];
      const queue: [object, string][] = [[root, '$']];
      while (queue.length > 0 && seen.size < limit) {
        const [node, path] = queue.shift()!;
        if (seen.has(node)) continue;
        seen.add(node);
        if (node === device || owner.get(node) === device) {
          found.push(path);
          continue;
        }
        if (ArrayBuffer.isView(node) || node instanceof ArrayBuffer) continue;
        const visit = (value: unknown, key: string) => {
          if (typeof value === 'object' && value !== null && !seen.has(value)) queue.push([value, `${path}${key}`]);
        };
        if (node instanceof Map) {
          for (const [k, v] of node) {
            visit(k, `.<key ${String(k)}>`);
            visit(v, `.get(${String(k)})`);
          }
        } else if (node instanceof Set) {
          let i = 0;
          for (const v of node) visit(v, `.<item ${i++}>`);
        }
        for (const key of Object.getOwnPropertyNames(node)) {
          const d = Object.getOwnPropertyDescriptor(node, key);
          if (d && 'value' in d) visit(d.value, Array.isArray(node) ? `[${key}]` : `.${key}`);
        }
      }
      return found;
    },
    uninstall() {
      for (const restore of restores.reverse()) restore();
      restores.length = 0;
    },
  };
}
