// modelIsVisible's rule (src/ui/scene-queries.ts): in the viewport AND drawn, told once per change; and the
// Vector3D shape of getDimensions() / getBoundingBoxCenter().
import { describe, expect, it } from 'vitest';
import { ModelVisibility, vector3D } from '../../src/ui/scene-queries.ts';

describe('ModelVisibility', () => {
  it('is visible only while both in view and drawn, and tells each flip once', () => {
    const told: boolean[] = [];
    const v = new ModelVisibility((visible) => told.push(visible));
    v.setInView(true);
    expect(v.visible).toBe(false);
    v.setDrawn(true);
    v.setDrawn(true);
    expect(v.visible).toBe(true);
    v.setInView(false);
    v.setDrawn(false); // already hidden: no second change
    v.setInView(true);
    v.setDrawn(true);
    expect(told).toEqual([true, false, true]);
  });
});

describe('vector3D', () => {
  it("has x, y, z and model-viewer's metre spelling", () => {
    const p = vector3D([0.5, 1, -0.25]);
    expect([p.x, p.y, p.z]).toEqual([0.5, 1, -0.25]);
    expect(String(p)).toBe('0.5m 1m -0.25m');
  });
});
