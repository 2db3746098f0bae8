import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { customElementsManifest } from '../../src/ui/custom-elements-manifest.ts';
import { OBSERVED_ATTRIBUTES } from '../../src/ui/element-attributes.ts';
import { OPTION_ATTRIBUTES } from '../../src/viewer/options.ts';

/**
 * The committed custom-elements.json is what the element's vocabulary gives (regenerate with
 * `node --import tsx scripts/write-custom-elements.ts`), and it names every attribute the element observes.
 */
describe('custom-elements.json', () => {
  it('is current', () => {
    const committed = JSON.parse(readFileSync(join(import.meta.dirname, '../../custom-elements.json'), 'utf8'));
    expect(committed).toEqual(customElementsManifest());
  });

  it('lists every observed attribute once, every option among them', () => {
    const manifest = customElementsManifest() as { modules: { declarations: { attributes: { name: string }[] }[] }[] };
    const names = manifest.modules[0].declarations[0].attributes.map((a) => a.name);
    expect([...names].sort()).toEqual([...OBSERVED_ATTRIBUTES].sort());
    expect(new Set(names).size).toBe(names.length);
    for (const attribute of Object.values(OPTION_ATTRIBUTES)) expect(names).toContain(attribute);
  });
});
