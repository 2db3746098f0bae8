// The environment cache: bounded LRU with reference counts; entries in use are never evicted, evicted ones are
// destroyed exactly once, concurrent requests share one build, failed builds are not cached.
import { describe, expect, it } from 'vitest';
import { ResourceCache } from '../../src/viewer/resource-cache.ts';

function cache(capacity: number) {
  const destroyed: string[] = [];
  const builds: string[] = [];
  const c = new ResourceCache<{ name: string }>(capacity, (v) => destroyed.push(v.name));
  const get = (key: string) => c.acquire(key, async () => (builds.push(key), { name: key }));
  return { c, destroyed, builds, get };
}

describe('ResourceCache', () => {
  it('evicts the least recently used idle entries beyond capacity, never one in use', async () => {
    const { c, destroyed, get } = cache(2);
    const a = await get('a');
    const b = await get('b');
    b.release();
    const d = await get('c'); // 3 entries, capacity 2: 'b' is the only idle one
    expect(destroyed).toEqual(['b']);
    a.release();
    d.release();
    expect(c.keys.sort()).toEqual(['a', 'c']);
    await (await get('e')).release();
    expect(destroyed).toEqual(['b', 'a']); // 'a' was used less recently than 'c'
    expect(c.keys.sort()).toEqual(['c', 'e']);
  });

  it('shares one build between concurrent requests and counts references', async () => {
    const { builds, get, destroyed, c } = cache(1);
    const [x, y] = await Promise.all([get('k'), get('k')]);
    expect(builds).toEqual(['k']);
    expect(x.value).toBe(y.value);
    x.release();
    x.release(); // idempotent
    await (await get('other')).release(); // 'k' still referenced by y: kept although over capacity
    expect(c.has('k')).toBe(true);
    y.release(); // now both idle, over capacity: the older release ('other') goes
    expect(destroyed).toEqual(['other']);
    expect(c.keys).toEqual(['k']);
  });

  it('does not cache a failed build', async () => {
    const destroyed: string[] = [];
    const c = new ResourceCache<string>(2, (v) => destroyed.push(v));
    let attempts = 0;
    const build = async () => {
      attempts++;
      if (attempts === 1) throw new Error('network');
      return 'ok';
    };
    await expect(c.acquire('k', build)).rejects.toThrow('network');
    expect(c.keys).toEqual([]);
    const h = await c.acquire('k', build);
    expect(h.value).toBe('ok');
    expect(() => new ResourceCache(0, () => {})).toThrow(RangeError);
  });
});
