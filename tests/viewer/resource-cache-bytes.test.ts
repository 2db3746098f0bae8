// The environment cache's byte budget (issue 18 §3): a count alone kept four idle environments of any size (four 8K
// skies are 1 GiB of GPU memory); with a budget, idle entries go, least recently used first, until the built ones
// hold at most maxBytes, while entries in use are never evicted, however large.
import { describe, expect, it } from 'vitest';
import { ResourceCache } from '../../src/viewer/resource-cache.ts';

function cache(capacity: number, maxBytes: number) {
  const destroyed: string[] = [];
  const c = new ResourceCache<{ name: string; bytes: number }>(capacity, (v) => destroyed.push(v.name), {
    maxBytes,
    sizeOf: (v) => v.bytes,
  });
  const get = (key: string, bytes: number) => c.acquire(key, async () => ({ name: key, bytes }));
  return { c, destroyed, get };
}

describe('ResourceCache byte budget', () => {
  it('lets idle entries go past maxBytes, least recently used first, below the count bound', async () => {
    const { c, destroyed, get } = cache(4, 100);
    (await get('a', 40)).release();
    (await get('b', 40)).release();
    expect(c.bytes).toBe(80);
    expect(destroyed).toEqual([]);
    (await get('c', 40)).release(); // 120 > 100: the oldest idle one ('a') goes
    expect(destroyed).toEqual(['a']);
    expect(c.bytes).toBe(80);
    expect(c.keys.sort()).toEqual(['b', 'c']);
    (await get('big', 90)).release(); // 170: 'b' then 'c' go; 'big' alone fits
    expect(destroyed).toEqual(['a', 'b', 'c']);
    expect(c.keys).toEqual(['big']);
    expect(c.bytes).toBe(90);
  });

  it('never evicts an entry in use, and lets go of it once released where it is over the budget', async () => {
    const { c, destroyed, get } = cache(4, 100);
    const a = await get('a', 80);
    const b = await get('b', 80);
    expect(c.bytes).toBe(160); // both in use: over the budget, kept
    expect(destroyed).toEqual([]);
    a.release(); // 'a' idle and the budget exceeded: it goes
    expect(destroyed).toEqual(['a']);
    expect(c.bytes).toBe(80);
    b.release(); // 80 ≤ 100: kept for a later viewer
    expect(c.has('b')).toBe(true);
  });

  it('counts discarded and cleared entries out of its bytes', async () => {
    const { c, get } = cache(4, 1000);
    (await get('a', 10)).release();
    (await get('b', 20)).release();
    expect(c.discard('a')).toBe(true);
    expect(c.bytes).toBe(20);
    c.clear();
    expect(c.bytes).toBe(0);
  });

  it('refuses a budget that is not positive', () => {
    expect(() => new ResourceCache<number>(4, () => undefined, { maxBytes: 0, sizeOf: () => 1 })).toThrow(RangeError);
  });
});
