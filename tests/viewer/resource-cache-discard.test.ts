import { describe, expect, it } from 'vitest';
import { ResourceCache } from '../../src/viewer/resource-cache.ts';

/**
 * ResourceCache.discard: the Viewer drops an environment's preview once its final build is on screen, unless another
 * viewer still shows it; an entry in use or still building must never be destroyed under its holder.
 */
describe('ResourceCache.discard', () => {
  it('destroys a built entry nobody holds, once; keeps entries in use or building', async () => {
    const destroyed: string[] = [];
    const cache = new ResourceCache<string>(4, (v) => destroyed.push(v));
    const a = await cache.acquire('a', () => 'A');
    expect(cache.discard('a')).toBe(false); // held
    a.release();
    expect(cache.discard('a')).toBe(true);
    expect(cache.discard('a')).toBe(false);
    expect([destroyed, cache.keys]).toEqual([['A'], []]);

    let finish!: (v: string) => void;
    const pending = cache.acquire('b', () => new Promise<string>((resolve) => (finish = resolve)));
    await Promise.resolve();
    expect(cache.discard('b')).toBe(false); // still building
    finish('B');
    (await pending).release();
    expect(cache.keys).toEqual(['b']);
    expect(cache.discard('missing')).toBe(false);
    expect(destroyed).toEqual(['A']);
  });
});
