import type { LoadedScene } from '../loader/messages.ts';
import type { DrawOrder } from '../loader/sort-scheduler.ts';
import { SplatBuffers } from '../render/splat-buffers.ts';
import { RelitRenderer } from '../render/relit-renderer.ts';
import type { GBufferLayout } from '../render/gbuffer-pass.ts';
import { resolveGBufferLayout, type GBufferLayoutChoice } from '../render/gbuffer-choice.ts';
import type { DebugView } from '../render/shade-pass.ts';
import type { EnvironmentMaps } from '../ibl/environment.ts';
import { ColorRenderer } from '../render/color-renderer.ts';
import type { RenderInputs, SplatRenderer } from '../render/splat-renderer.ts';
import type { BuiltEnvironment } from './environment-source.ts';
import type { DrawnGBuffer } from '../render/gbuffer-probe.ts';

/**
 * One loaded scene on one device, DOM-free: its GPU buffers, the renderer its kind needs (relit for Ref-Gaussian,
 * colour for 3DGS/2DGS), the latest draw order and the environment. What the element (src/ui) draws through, and
 * what the Dawn tests drive directly.
 */
export class SceneView {
  readonly scene: LoadedScene;
  readonly relit: boolean;
  private readonly device: GPUDevice;
  private readonly format: GPUTextureFormat;
  private readonly splats: SplatBuffers;
  private renderer: SplatRenderer | null = null;
  private orderVersion = 0;
  private gbufferChoice: GBufferLayoutChoice;
  /** The layout the relit renderer has (or will be made with): the choice resolved for the last view drawn. */
  private gbuffer: GBufferLayout;
  private view: DebugView = 'shaded';
  private maps: EnvironmentMaps | null = null;
  /** A host reads depth back (hotspots, picking): `auto` resolves to a layout that stores it. */
  private depthNeeded = false;
  /** The background sky: the maps' own, or a skybox built beside them. */
  private sky: GPUTexture | null = null;

  /**
   * `gbuffer`: the relit G-buffer's layout (src/render/gbuffer-pass.ts), or `auto` (src/render/gbuffer-choice.ts:
   * compact where the scene and the view allow); colour scenes have none to choose.
   */
  constructor(
    device: GPUDevice,
    scene: LoadedScene,
    format: GPUTextureFormat,
    gbuffer: GBufferLayoutChoice = 'precise',
  ) {
    this.device = device;
    this.scene = scene;
    this.format = format;
    this.gbufferChoice = gbuffer;
    this.gbuffer = this.resolveLayout();
    this.relit = scene.kind === 'ref-gaussian';
    this.splats = new SplatBuffers(device, scene);
    if (!this.relit) this.renderer = new ColorRenderer(device, this.splats, format);
  }

  setOrder(order: DrawOrder): void {
    this.splats.setOrder(order.indices, order.visible);
    this.orderVersion++;
  }

  get hasOrder(): boolean {
    return this.orderVersion > 0;
  }

  /** The environment to shade with (relit) or draw as the sky; the caller keeps ownership. */
  setEnvironment(environment: BuiltEnvironment | null): void {
    if (this.renderer instanceof ColorRenderer) this.renderer.setSky(environment?.sky ?? null);
    else if (environment?.maps) {
      this.maps = environment.maps;
      this.sky = environment.sky;
      if (this.renderer instanceof RelitRenderer) this.renderer.setEnvironment(environment.maps, environment.sky);
      else this.renderer = this.relitRenderer(environment.maps);
    }
  }

  /** The relit G-buffer's layout now (null for a colour scene). */
  get gbufferLayout(): GBufferLayout | null {
    return this.relit ? this.gbuffer : null;
  }

  /** A relit scene's renderer is made again if the layout this resolves to differs (its next frame draws everything). */
  setGBufferLayout(choice: GBufferLayoutChoice): void {
    this.gbufferChoice = choice;
    this.useLayout(this.resolveLayout());
  }

  /** Whether a host reads depth back from the G-buffer (hotspot occlusion, picking): `auto` then keeps it. */
  setDepthNeeded(needed: boolean): void {
    this.depthNeeded = needed;
    this.useLayout(this.resolveLayout());
  }

  /** The relit G-buffer the last frame drew (null for a colour scene, which has no depth or normal, and before a frame). */
  get drawnGBuffer(): DrawnGBuffer | null {
    return this.renderer instanceof RelitRenderer ? this.renderer.drawnGBuffer : null;
  }

  private resolveLayout(): GBufferLayout {
    return resolveGBufferLayout(this.gbufferChoice, this.view, this.scene.baseBound, this.depthNeeded);
  }

  private useLayout(layout: GBufferLayout): void {
    if (layout === this.gbuffer) return;
    this.gbuffer = layout;
    if (this.renderer instanceof RelitRenderer && this.maps) {
      this.renderer.destroy();
      this.renderer = this.relitRenderer(this.maps);
    }
  }

  private relitRenderer(maps: EnvironmentMaps): RelitRenderer {
    return new RelitRenderer(this.device, this.splats, maps, this.format, { gbuffer: this.gbuffer, sky: this.sky });
  }

  /** Whether a frame can be drawn: an order exists and, for a relit scene, maps. */
  get ready(): boolean {
    return this.hasOrder && this.renderer !== null;
  }

  /** Draws if anything changed; returns whether work was submitted (false when not ready). */
  render(inputs: Omit<RenderInputs, 'orderVersion'>): boolean {
    if (!this.ready) return false;
    if (this.relit && inputs.settings.view !== this.view) {
      this.view = inputs.settings.view;
      this.useLayout(this.resolveLayout());
    }
    return this.renderer!.render({ ...inputs, orderVersion: this.orderVersion });
  }

  destroy(): void {
    this.renderer?.destroy();
    this.splats.destroy();
  }
}
