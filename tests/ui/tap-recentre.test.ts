import { describe, expect, it } from 'vitest';
import { TAP_MAX_MS, TAP_MAX_PX, TapRecentre } from '../../src/ui/tap-recentre.ts';
import type { Vec3 } from '../../src/viewer/index.ts';

/**
 * What counts as a tap (src/ui/tap-recentre.ts): one primary pointer released soon and near where it went down
 * recentres on what the pick finds; a long press, a drag, a second finger, a right button or disable-tap do not.
 * The browser test (tests/browser/element-hotspot-api.test.ts) checks the picked target on a rendered scene.
 */

interface Pointer {
  id?: number;
  x: number;
  y: number;
  t: number;
  primary?: boolean;
  type?: string;
  button?: number;
}

/** A stand-in canvas at (100, 50) on the page, dispatching pointer-like events. */
function surface() {
  const target = new EventTarget() as EventTarget & { getBoundingClientRect(): { left: number; top: number } };
  target.getBoundingClientRect = () => ({ left: 100, top: 50 });
  const fire = (type: string, p: Pointer) => {
    const e = new Event(type);
    const fields = {
      pointerId: p.id ?? 1,
      clientX: p.x,
      clientY: p.y,
      timeStamp: p.t,
      isPrimary: p.primary ?? true,
      pointerType: p.type ?? 'mouse',
      button: p.button ?? 0,
    };
    for (const [k, v] of Object.entries(fields)) Object.defineProperty(e, k, { value: v });
    target.dispatchEvent(e);
  };
  return { target, fire };
}

function setup(enabled = () => true, pick: (x: number, y: number) => Promise<Vec3 | null> = async () => [1, 2, 3]) {
  const { target, fire } = surface();
  const picks: [number, number][] = [];
  const recentred: (Vec3 | null)[] = [];
  const taps = new TapRecentre(target as unknown as HTMLElement, {
    enabled,
    pick: (x, y) => {
      picks.push([x, y]);
      return pick(x, y);
    },
    recentre: (p) => recentred.push(p),
  });
  const settle = () => new Promise((r) => setTimeout(r, 0));
  return { fire, picks, recentred, taps, settle };
}

describe('TapRecentre', () => {
  it('a quick press and release in place picks at the element-relative point and recentres on the hit', async () => {
    const { fire, picks, recentred, settle } = setup();
    fire('pointerdown', { x: 150, y: 90, t: 1000 });
    fire('pointermove', { x: 152, y: 91, t: 1050 });
    fire('pointerup', { x: 152, y: 91, t: 1000 + TAP_MAX_MS - 1 });
    await settle();
    expect(picks).toEqual([[52, 41]]);
    expect(recentred).toEqual([[1, 2, 3]]);
  });

  it('a tap off the object recentres on null (the page target)', async () => {
    const { fire, recentred, settle } = setup(undefined, async () => null);
    fire('pointerdown', { x: 150, y: 90, t: 0 });
    fire('pointerup', { x: 150, y: 90, t: 10 });
    await settle();
    expect(recentred).toEqual([null]);
  });

  it('a long press, a drag (even one that comes back), a right button or a second finger is no tap', async () => {
    const { fire, picks, settle } = setup();
    fire('pointerdown', { x: 150, y: 90, t: 0 });
    fire('pointerup', { x: 150, y: 90, t: TAP_MAX_MS + 1 });
    fire('pointerdown', { x: 150, y: 90, t: 1000 });
    fire('pointermove', { x: 150 + TAP_MAX_PX + 1, y: 90, t: 1020 });
    fire('pointermove', { x: 150, y: 90, t: 1040 });
    fire('pointerup', { x: 150, y: 90, t: 1060 });
    fire('pointerdown', { x: 150, y: 90, t: 2000, button: 2 });
    fire('pointerup', { x: 150, y: 90, t: 2010, button: 2 });
    fire('pointerdown', { id: 5, x: 150, y: 90, t: 3000, type: 'touch' });
    fire('pointerdown', { id: 6, x: 200, y: 90, t: 3010, type: 'touch', primary: false });
    fire('pointerup', { id: 5, x: 150, y: 90, t: 3050, type: 'touch' });
    await settle();
    expect(picks).toEqual([]);
  });

  it('does nothing while disabled, nor after dispose; a later tap supersedes a pick still reading back', async () => {
    let on = false;
    const resolvers: ((p: Vec3 | null) => void)[] = [];
    const { fire, picks, recentred, taps, settle } = setup(
      () => on,
      () => new Promise((r) => resolvers.push(r)),
    );
    fire('pointerdown', { x: 150, y: 90, t: 0 });
    fire('pointerup', { x: 150, y: 90, t: 10 });
    expect(picks).toEqual([]);
    on = true;
    for (const t of [100, 200]) {
      fire('pointerdown', { x: 150, y: 90, t });
      fire('pointerup', { x: 150, y: 90, t: t + 10 });
    }
    resolvers[1]([4, 5, 6]);
    resolvers[0]([7, 8, 9]);
    await settle();
    expect(recentred).toEqual([[4, 5, 6]]);
    taps.dispose();
    fire('pointerdown', { x: 150, y: 90, t: 300 });
    fire('pointerup', { x: 150, y: 90, t: 310 });
    expect(picks.length).toBe(2);
  });
});
