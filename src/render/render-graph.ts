// A small, explicit render graph. Passes name the resources they read and write; the graph orders them once
// (constructor), and per executed frame culls what the settings do not need, allocates the transient textures
// the remaining passes use, and encodes them into one command encoder. Render on demand: a frame whose version
// keys and size equal the last executed frame's records nothing. DOM-free: any GPUDevice works.

import { RelightError } from '../errors.ts';
import { releaseAfterSubmittedWork } from '../gpu/release-after-work.ts';
import type {
  FrameContext,
  GraphImports,
  GraphSize,
  ImportedResource,
  PassResources,
  RenderGraphFrame,
  RenderGraphOptions,
  RenderGraphPass,
  RenderGraphPlan,
  TransientTextureDescriptor,
} from './render-graph-types.ts';

export type {
  FrameContext,
  GraphImports,
  GraphSize,
  ImportedResource,
  PassResources,
  RenderGraphFrame,
  RenderGraphOptions,
  RenderGraphPass,
  RenderGraphPlan,
  TransientSize,
  TransientTextureDescriptor,
} from './render-graph-types.ts';

/** A pass after validation: `writes` includes the transients it declares; `position` is its index in `order`. */
interface PassNode<S> {
  readonly pass: RenderGraphPass<S>;
  readonly name: string;
  readonly reads: readonly string[];
  readonly writes: readonly string[];
  readonly declared: ReadonlySet<string>;
  /** Writes a graph output: recorded in every executed frame. */
  readonly writesOutput: boolean;
  position: number;
  /** What the pass last ran with (its dependsOn keys' values and the size); null = must run. */
  lastRun: { readonly keys: readonly unknown[]; readonly width: number; readonly height: number } | null;
}

interface Allocation {
  readonly texture: GPUTexture;
  readonly view: GPUTextureView;
  readonly width: number;
  readonly height: number;
  readonly format: GPUTextureFormat;
  readonly usage: GPUTextureUsageFlags;
}

function fail(message: string): never {
  throw new RelightError('internal', `RenderGraph: ${message}`);
}

const quote = (names: Iterable<string>): string => [...names].map((n) => `'${n}'`).join(', ');

function unique(names: readonly string[]): string[] {
  return [...new Set(names)];
}

function isTexture(r: ImportedResource): r is GPUTexture {
  return typeof (r as Partial<GPUTexture>).createView === 'function';
}

function isBuffer(r: ImportedResource): r is GPUBuffer {
  return typeof (r as Partial<GPUBuffer>).mapAsync === 'function';
}

function isPositiveInteger(n: number): boolean {
  return Number.isInteger(n) && n > 0;
}

export class RenderGraph<S> {
  /** Every pass, in dependency order (stable: independent passes keep declaration order). */
  readonly order: readonly string[];
  private readonly device: GPUDevice;
  private readonly label: string;
  private readonly nodes: readonly PassNode<S>[];
  private readonly imports: ReadonlySet<string>;
  private readonly outputs: ReadonlySet<string>;
  /** Transient name → the pass that declares it. */
  private readonly transientOwner = new Map<string, PassNode<S>>();
  /** Resource name → its writers, in order. */
  private readonly writers = new Map<string, PassNode<S>[]>();
  private readonly allocations = new Map<string, Allocation>();
  private lastVersion: Readonly<Record<string, unknown>> | null = null;
  private lastSize: GraphSize | null = null;
  private dirty = true;
  private disposed = false;
  private frames = 0;
  private lastPlan: Omit<RenderGraphPlan, 'transients' | 'frames'>;

  /** Validates and orders the passes; a cycle, an unproduced read or two unordered writers throw (RelightError 'internal'). */
  constructor(device: GPUDevice, options: RenderGraphOptions<S>) {
    this.device = device;
    this.label = options.label ?? 'RenderGraph';
    this.outputs = new Set(options.outputs ?? []);
    this.imports = new Set([...(options.imports ?? []), ...this.outputs]);
    const declared = this.validate(options.passes);
    const preds = this.edges(declared);
    this.nodes = this.sort(declared, preds);
    this.nodes.forEach((n, i) => (n.position = i));
    for (const list of this.writers.values()) list.sort((a, b) => a.position - b.position);
    this.checkWriterOrder(declared, preds);
    this.order = this.nodes.map((n) => n.name);
    this.lastPlan = { order: this.order, passes: [], kept: [], disabled: [], culled: [] };
  }

  /** The compiled plan: static order, and what the last executed frame ran and which transients exist now. */
  get plan(): RenderGraphPlan {
    return { ...this.lastPlan, transients: new Set(this.allocations.keys()), frames: this.frames };
  }

  /** The transient texture `name` if it exists now (for inspection and tests). */
  transientTexture(name: string): GPUTexture | undefined {
    return this.allocations.get(name)?.texture;
  }

  /** Makes the next frame() execute even if nothing changed. */
  invalidate(): void {
    this.dirty = true;
    for (const node of this.nodes) node.lastRun = null;
  }

  /**
   * Executes the frame unless its size and version equal the last executed frame's (and no invalidate() since),
   * or its size is zero: then nothing is recorded and it returns false. Otherwise culls, allocates, encodes every
   * needed pass into one command encoder and submits; returns true when a command buffer was submitted.
   */
  frame(input: RenderGraphFrame<S>): boolean {
    if (this.disposed) fail('frame() after dispose()');
    const { width, height } = input.size;
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 0 || height < 0) {
      fail(`frame size must be non-negative integers, got ${width}×${height}`);
    }
    if (width === 0 || height === 0) return false;
    if (!this.dirty && !this.changed(input.version, width, height)) return false;

    const ctx: FrameContext<S> = { settings: input.settings, size: { width, height }, frameIndex: this.frames };
    const enabled = this.nodes.map((n) => n.pass.enabled?.(ctx) ?? true);
    const live = this.cull(enabled);
    const needed = this.nodes.filter((n) => live[n.position]);
    const created = this.allocate(needed, ctx);
    const running = this.stale(needed, created, input.version, width, height);
    const imports = typeof input.imports === 'function' ? input.imports() : (input.imports ?? {});
    this.checkImports(running, imports);

    if (running.length > 0) {
      const encoder = this.device.createCommandEncoder({ label: this.label });
      const views = new Map<string, GPUTextureView>();
      for (const node of running) node.pass.execute(encoder, this.access(node, imports, views), ctx);
      this.device.queue.submit([encoder.finish()]);
    }
    for (const node of running) {
      node.lastRun = { keys: (node.pass.dependsOn ?? []).map((k) => input.version[k]), width, height };
    }
    // A pass that is not needed now holds no transients: it runs again when it is needed next.
    for (const node of this.nodes) if (!live[node.position]) node.lastRun = null;

    this.lastPlan = {
      order: this.order,
      passes: running.map((n) => n.name),
      kept: needed.filter((n) => !running.includes(n)).map((n) => n.name),
      disabled: this.nodes.filter((n) => !enabled[n.position]).map((n) => n.name),
      culled: this.nodes.filter((n) => enabled[n.position] && !live[n.position]).map((n) => n.name),
    };
    this.frames++;
    this.lastVersion = { ...input.version };
    this.lastSize = { width, height };
    this.dirty = false;
    return running.length > 0;
  }

  /** Frees every transient texture (once the submitted work is done); the graph cannot render afterwards. */
  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    releaseAfterSubmittedWork(this.device, [...this.allocations.values()].map((a) => a.texture));
    this.allocations.clear();
  }

  // ---- compile -------------------------------------------------------------------------------------------

  private validate(passes: readonly RenderGraphPass<S>[]): PassNode<S>[] {
    const byName = new Map<string, PassNode<S>>();
    const nodes = passes.map((pass) => {
      if (typeof pass.name !== 'string' || pass.name === '') fail('every pass needs a non-empty name');
      if (byName.has(pass.name)) fail(`two passes are named '${pass.name}'`);
      const transients = Object.keys(pass.transients ?? {});
      const reads = unique(pass.reads ?? []);
      const writes = unique([...(pass.writes ?? []), ...transients]);
      const writesOutput = writes.some((w) => this.outputs.has(w));
      const node: PassNode<S> = { pass, name: pass.name, reads, writes, declared: new Set([...reads, ...writes]), writesOutput, position: -1, lastRun: null };
      byName.set(pass.name, node);
      for (const t of transients) {
        if (this.imports.has(t)) fail(`pass '${pass.name}' declares transient '${t}', which the graph also imports`);
        const owner = this.transientOwner.get(t);
        if (owner) fail(`transient '${t}' is declared by two passes, '${owner.name}' and '${pass.name}'`);
        this.transientOwner.set(t, node);
      }
      for (const w of writes) {
        const list = this.writers.get(w);
        if (list) list.push(node);
        else this.writers.set(w, [node]);
      }
      return node;
    });
    for (const node of nodes) {
      for (const w of node.writes) {
        if (!this.transientOwner.has(w) && !this.imports.has(w)) {
          fail(`pass '${node.name}' writes '${w}', which no pass declares as a transient and the graph does not import`);
        }
      }
      for (const r of node.reads) {
        if (!this.writers.has(r) && !this.imports.has(r)) fail(`pass '${node.name}' reads '${r}', which no pass writes and the graph does not import`);
      }
      for (const a of node.pass.after ?? []) {
        if (a === node.name) fail(`pass '${node.name}' lists itself in after`);
        if (!byName.has(a)) fail(`pass '${node.name}' runs after '${a}', which is not a pass of the graph`);
      }
    }
    for (const o of this.outputs) if (!this.writers.has(o)) fail(`output '${o}' is written by no pass`);
    return nodes;
  }

  /** Predecessors of each pass (declaration index → reason: the resource, or 'after'). */
  private edges(nodes: readonly PassNode<S>[]): Map<number, string>[] {
    const index = new Map(nodes.map((n, i) => [n, i]));
    const byName = new Map(nodes.map((n, i) => [n.name, i]));
    const preds = nodes.map(() => new Map<number, string>());
    nodes.forEach((node, i) => {
      for (const r of node.reads) {
        if (node.writes.includes(r)) continue; // read-modify-write: ordered against other writers by `after`
        for (const w of this.writers.get(r) ?? []) if (!preds[i].has(index.get(w)!)) preds[i].set(index.get(w)!, `'${r}'`);
      }
      for (const a of node.pass.after ?? []) if (!preds[i].has(byName.get(a)!)) preds[i].set(byName.get(a)!, 'after');
    });
    return preds;
  }

  /** Kahn's algorithm, always taking the earliest-declared ready pass. */
  private sort(nodes: readonly PassNode<S>[], preds: readonly Map<number, string>[]): PassNode<S>[] {
    const placed = nodes.map(() => false);
    const out: PassNode<S>[] = [];
    while (out.length < nodes.length) {
      const next = nodes.findIndex((_, i) => !placed[i] && [...preds[i].keys()].every((p) => placed[p]));
      if (next < 0) this.reportCycle(nodes, preds, placed);
      placed[next] = true;
      out.push(nodes[next]);
    }
    return out;
  }

  private reportCycle(nodes: readonly PassNode<S>[], preds: readonly Map<number, string>[], placed: readonly boolean[]): never {
    // Every unplaced pass has an unplaced predecessor: walk predecessors until one repeats.
    const path: number[] = [];
    let cur = placed.indexOf(false);
    while (!path.includes(cur)) {
      path.push(cur);
      cur = [...preds[cur].keys()].find((p) => !placed[p])!;
    }
    const cycle = path.slice(path.indexOf(cur)).reverse(); // forward order: each runs before the next
    const steps = cycle.map((from, k) => {
      const to = cycle[(k + 1) % cycle.length];
      return `'${nodes[from].name}' -(${preds[to].get(from)})-> `;
    });
    fail(`the passes form a cycle: ${steps.join('')}'${nodes[cycle[0]].name}'`);
  }

  /** Two writers of one resource must be ordered by some dependency path. */
  private checkWriterOrder(declared: readonly PassNode<S>[], preds: readonly Map<number, string>[]): void {
    const ancestors = new Map<PassNode<S>, Set<PassNode<S>>>();
    for (const node of this.nodes) {
      const set = new Set<PassNode<S>>();
      for (const p of preds[declared.indexOf(node)].keys()) {
        set.add(declared[p]);
        for (const a of ancestors.get(declared[p])!) set.add(a);
      }
      ancestors.set(node, set);
    }
    for (const [resource, list] of this.writers) {
      for (let i = 0; i < list.length; i++) {
        for (let j = i + 1; j < list.length; j++) {
          if (!ancestors.get(list[j])!.has(list[i])) {
            fail(`'${resource}' has two writers with no order between them, '${list[i].name}' and '${list[j].name}': give one the other in after`);
          }
        }
      }
    }
  }

  // ---- per frame -----------------------------------------------------------------------------------------

  private changed(version: Readonly<Record<string, unknown>>, width: number, height: number): boolean {
    const last = this.lastVersion;
    if (!last || !this.lastSize || this.lastSize.width !== width || this.lastSize.height !== height) return true;
    const keys = Object.keys(version);
    if (keys.length !== Object.keys(last).length) return true;
    return keys.some((k) => !(k in last) || !Object.is(last[k], version[k]));
  }

  /**
   * Live passes: enabled writers of an output, then (backwards through the order) the enabled writers, earlier in
   * the order, of what a live pass reads. A live pass reading a transient that no enabled pass writes is an error.
   */
  private cull(enabled: readonly boolean[]): boolean[] {
    const live = this.nodes.map(() => false);
    for (let i = this.nodes.length - 1; i >= 0; i--) {
      const node = this.nodes[i];
      if (!enabled[i]) continue;
      if (node.writes.some((w) => this.outputs.has(w))) live[i] = true;
      if (!live[i]) continue;
      for (const r of node.reads) {
        const writers = this.writers.get(r) ?? [];
        for (const w of writers) if (w.position < i && enabled[w.position]) live[w.position] = true;
        if (this.transientOwner.has(r) && !writers.some((w) => enabled[w.position])) {
          fail(`pass '${node.name}' reads transient '${r}', but every pass that writes it (${quote(writers.map((w) => w.name))}) is disabled`);
        }
      }
    }
    return live;
  }

  private checkImports(running: readonly PassNode<S>[], imports: GraphImports): void {
    for (const name of Object.keys(imports)) if (!this.imports.has(name)) fail(`frame imports '${name}', which the graph does not declare`);
    for (const node of running) {
      for (const name of node.declared) {
        if (this.imports.has(name) && imports[name] == null) fail(`pass '${node.name}' uses import '${name}', which the frame does not provide`);
      }
    }
  }

  /** Creates, resizes and releases transients for the needed passes; returns the names created (new contents). */
  private allocate(running: readonly PassNode<S>[], ctx: FrameContext<S>): Set<string> {
    const created = new Set<string>();
    const needed = new Set<string>();
    for (const node of running) for (const name of node.declared) if (this.transientOwner.has(name)) needed.add(name);
    const released: GPUTexture[] = [];
    for (const [name, alloc] of this.allocations) {
      if (!needed.has(name)) {
        released.push(alloc.texture);
        this.allocations.delete(name);
      }
    }
    for (const name of needed) {
      const owner = this.transientOwner.get(name)!;
      const entry = owner.pass.transients![name];
      const desc: TransientTextureDescriptor = typeof entry === 'function' ? entry(ctx) : entry;
      const [width, height] = desc.size === undefined || desc.size === 'target' ? [ctx.size.width, ctx.size.height] : desc.size;
      if (!isPositiveInteger(width) || !isPositiveInteger(height)) fail(`transient '${name}' of pass '${owner.name}' has size ${width}×${height}`);
      const old = this.allocations.get(name);
      if (old && old.width === width && old.height === height && old.format === desc.format && old.usage === desc.usage) continue;
      if (old) released.push(old.texture);
      const label = `RenderGraph.${name}`;
      const texture = this.device.createTexture({ label, size: [width, height], format: desc.format, usage: desc.usage });
      this.allocations.set(name, { texture, view: texture.createView({ label }), width, height, format: desc.format, usage: desc.usage });
      created.add(name);
    }
    // Earlier frames may still read them: let go once the submitted work is done.
    releaseAfterSubmittedWork(this.device, released);
    return created;
  }

  /** The needed passes to record now, in order (see RenderGraphPass.dependsOn). */
  private stale(needed: readonly PassNode<S>[], created: ReadonlySet<string>, version: Readonly<Record<string, unknown>>, width: number, height: number): PassNode<S>[] {
    const rewritten = new Set<string>();
    const out: PassNode<S>[] = [];
    for (const node of needed) {
      const keys = node.pass.dependsOn;
      for (const k of keys ?? []) if (!(k in version)) fail(`pass '${node.name}' depends on version key '${k}', which the frame does not give`);
      const last = node.lastRun;
      const run =
        node.writesOutput || keys === undefined || last === null || last.width !== width || last.height !== height ||
        keys.some((k, i) => !Object.is(last.keys[i], version[k])) ||
        node.writes.some((w) => created.has(w)) || node.reads.some((r) => rewritten.has(r));
      if (!run) continue;
      out.push(node);
      for (const w of node.writes) rewritten.add(w);
    }
    return out;
  }

  private access(node: PassNode<S>, imports: GraphImports, views: Map<string, GPUTextureView>): PassResources {
    // Transient and import names are disjoint, and every transient a running pass declares is allocated.
    const lookup = (name: string): { transient: Allocation } | { imported: ImportedResource } => {
      if (!node.declared.has(name)) fail(`pass '${node.name}' uses '${name}', which it does not declare in reads, writes or transients`);
      const transient = this.allocations.get(name);
      return transient ? { transient } : { imported: imports[name] };
    };
    const kind = (r: ImportedResource): string => (isBuffer(r) ? 'buffer' : isTexture(r) ? 'texture' : 'texture view');
    return {
      texture: (name) => {
        const r = lookup(name);
        if ('transient' in r) return r.transient.texture;
        if (isTexture(r.imported)) return r.imported;
        return fail(`pass '${node.name}' asks for texture '${name}', which was imported as a ${kind(r.imported)}`);
      },
      view: (name) => {
        const r = lookup(name);
        if ('transient' in r) return r.transient.view;
        const imported = r.imported;
        if (isBuffer(imported)) return fail(`pass '${node.name}' asks for a view of '${name}', which was imported as a buffer`);
        if (!isTexture(imported)) return imported;
        let view = views.get(name);
        if (!view) views.set(name, (view = imported.createView({ label: `RenderGraph.${name}` })));
        return view;
      },
      buffer: (name) => {
        const r = lookup(name);
        if ('transient' in r) return fail(`pass '${node.name}' asks for buffer '${name}', which is a transient texture`);
        if (isBuffer(r.imported)) return r.imported;
        return fail(`pass '${node.name}' asks for buffer '${name}', which was imported as a ${kind(r.imported)}`);
      },
    };
  }
}
