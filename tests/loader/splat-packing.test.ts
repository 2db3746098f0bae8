import { describe, expect, it } from 'vitest';
import { parsePly } from '../../src/loader/ply-parser.ts';
import {
  packQuaternion,
  packSplats,
  quaternionNormal,
  unpackQuaternion,
  unpackSplat,
  usedShDegree,
} from '../../src/loader/splat-packing.ts';
import { bytesPerSplat, RECORD_WORDS } from '../../src/format/splat-layout.ts';
import { fromHalf, toHalf } from '../../src/util/half.ts';
import type { SplatCloud } from '../../src/loader/splat-cloud.ts';
import { floatElement, gaussianProperties, randomRow, rng, writePly } from '../helpers/ply-writer.ts';

function cloudOf(names: string[], n: number, seed = 5): SplatCloud {
  const r = rng(seed);
  const rows = Array.from({ length: n }, () => randomRow(names, r));
  return parsePly(writePly('binary_little_endian', [floatElement(names, rows)])).cloud;
}

const angleDeg = (a: number[], b: number[]) => {
  const d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const na = Math.hypot(a[0], a[1], a[2]),
    nb = Math.hypot(b[0], b[1], b[2]);
  return (Math.acos(Math.min(1, Math.abs(d) / (na * nb))) * 180) / Math.PI;
};

describe('half-float conversion', () => {
  it('rounds to nearest even and agrees with the binary16 definition', () => {
    expect(toHalf(1)).toBe(0x3c00);
    expect(toHalf(-2)).toBe(0xc000);
    expect(toHalf(65504)).toBe(0x7bff);
    expect(toHalf(65520)).toBe(0x7c00); // rounds up to Inf
    expect(toHalf(2 ** -24)).toBe(1); // smallest subnormal
    expect(toHalf(1 + 2 ** -11)).toBe(0x3c00); // tie → even
    expect(toHalf(1 + 3 * 2 ** -11)).toBe(0x3c02);
    expect(Number.isNaN(fromHalf(toHalf(NaN)))).toBe(true);
    const r = rng(1);
    for (let i = 0; i < 2000; i++) {
      const x = (r() - 0.5) * 2 ** (Math.floor(r() * 30) - 14);
      const back = fromHalf(toHalf(x));
      expect(Math.abs(back - x)).toBeLessThanOrEqual(Math.max(Math.abs(x) * 2 ** -11, 2 ** -25) * 1.0001);
    }
  });
});

describe('quaternion packing', () => {
  it('stores any unit quaternion within 0.25° of rotation and treats q and −q alike', () => {
    const r = rng(2);
    for (let i = 0; i < 5000; i++) {
      let q = [r() * 2 - 1, r() * 2 - 1, r() * 2 - 1, r() * 2 - 1];
      const n = Math.hypot(...q);
      q = q.map((v) => v / n);
      const back = unpackQuaternion(packQuaternion(q[0], q[1], q[2], q[3]));
      const dot = Math.abs(q[0] * back[0] + q[1] * back[1] + q[2] * back[2] + q[3] * back[3]);
      expect((2 * Math.acos(Math.min(1, dot)) * 180) / Math.PI).toBeLessThan(0.25);
      expect(packQuaternion(-q[0], -q[1], -q[2], -q[3])).toBe(packQuaternion(q[0], q[1], q[2], q[3]));
    }
  });
});

describe('splat packing', () => {
  it('fits a Ref-Gaussian splat without higher SH in 32 bytes, and leaves out what a kind does not have', () => {
    expect(bytesPerSplat('ref-gaussian', 0)).toBe(32);
    expect(bytesPerSplat('2dgs', 0)).toBeLessThan(bytesPerSplat('3dgs', 0));
    expect(bytesPerSplat('3dgs', 3)).toBe(4 * (RECORD_WORDS['3dgs'] + 23));
    const packed = packSplats(cloudOf(gaussianProperties({ scales: 2, material: true }), 10));
    expect(packed.streams.records.stride).toBe(8);
    expect(packed.streams.shRest).toBeUndefined();
  });

  it('decodes every attribute within its documented error', () => {
    const names = gaussianProperties({ scales: 2, material: true, shRest: 45 });
    const cloud = cloudOf(names, 2000);
    const packed = packSplats(cloud);
    expect(packed.shDegree).toBe(3);
    const ext = packed.quantization.extent;
    for (let i = 0; i < cloud.count; i++) {
      const d = unpackSplat(packed, i);
      for (let a = 0; a < 3; a++) {
        expect(Math.abs(d.position[a] - cloud.positions[i * 3 + a])).toBeLessThanOrEqual(ext[a] * 2 ** -21 + 1e-6);
      }
      const q = Array.from(cloud.rotations.subarray(i * 4, i * 4 + 4));
      expect(angleDeg(quaternionNormal(q[0], q[1], q[2], q[3]), quaternionNormal(...d.rotation))).toBeLessThan(0.25);
      for (let k = 0; k < 2; k++) expect(Math.abs(d.scale[k] / cloud.scales[i * 2 + k] - 1)).toBeLessThan(2 ** -10);
      for (let c = 0; c < 3; c++)
        expect(Math.abs(d.color[c] - cloud.colors[i * 3 + c])).toBeLessThan(
          Math.abs(cloud.colors[i * 3 + c]) * 2 ** -10 + 1e-6,
        );
      expect(Math.abs(d.opacity - cloud.opacities[i])).toBeLessThanOrEqual(0.5 / 65535 + 1e-9);
      const m = cloud.material!;
      expect(Math.abs(d.material!.reflectance - m.reflectance[i])).toBeLessThanOrEqual(0.5 / 65535 + 1e-9);
      expect(Math.abs(d.material!.roughness - m.roughness[i])).toBeLessThanOrEqual(0.5 / 65535 + 1e-9);
      for (let c = 0; c < 3; c++)
        expect(Math.abs(d.material!.albedo[c] - m.albedo[i * 3 + c])).toBeLessThanOrEqual(0.5 / 255 + 1e-9);
      for (let j = 0; j < 45; j++) {
        const x = cloud.shRest![i * 45 + j];
        expect(Math.abs(d.shRest[j] - x)).toBeLessThanOrEqual(Math.abs(x) * 2 ** -11 + 2 ** -24);
      }
    }
  });

  it('keeps tiny (1e-4) and large splat scales in the f16 range without underflow', () => {
    const names = gaussianProperties();
    const cloud = cloudOf(names, 10);
    for (let i = 0; i < cloud.scales.length; i++) cloud.scales[i] = i % 2 ? 1e-4 : 3000;
    const packed = packSplats(cloud);
    for (let i = 0; i < cloud.count; i++) {
      const d = unpackSplat(packed, i);
      d.scale.forEach((s, k) => expect(Math.abs(s / cloud.scales[i * 3 + k] - 1)).toBeLessThan(2 ** -10));
    }
  });

  it('uploads only SH bands that carry data', () => {
    const names = gaussianProperties({ shRest: 45 });
    const cloud = cloudOf(names, 20);
    const rest = cloud.shRest!;
    for (let i = 0; i < cloud.count; i++) rest.fill(0, i * 45 + 3 * 3, i * 45 + 45); // only band 1 non-zero
    expect(usedShDegree(cloud)).toBe(1);
    expect(packSplats(cloud).streams.shRest!.stride).toBe(5); // 9 halves → 5 words
    rest.fill(0);
    expect(packSplats(cloud).streams.shRest).toBeUndefined();
    expect(packSplats(cloudOf(names, 20), { maxShDegree: 2 }).shDegree).toBe(2);
  });
});

describe('fast half conversion from float bits', () => {
  it('matches the reference conversion everywhere, saturating instead of overflowing', async () => {
    const { halfFromFloatBits } = await import('../../src/util/half.ts');
    const f = new Float32Array(1),
      u = new Uint32Array(f.buffer);
    const r = rng(4);
    const values = [0, -0, 1, -1, 65504, 65519, 65520, 1e6, -1e6, 6.1e-5, 5.96e-8, 1e-9, 2 ** -14, 1 + 2 ** -11, NaN];
    for (let i = 0; i < 20000; i++) values.push((r() - 0.5) * 2 ** (Math.floor(r() * 44) - 28));
    for (const v of values) {
      f[0] = v;
      const expected = Math.abs(f[0]) >= 65520 ? (f[0] < 0 ? 0xfbff : 0x7bff) : toHalf(f[0]);
      const got = halfFromFloatBits(u[0]);
      if (Number.isNaN(v)) expect(Number.isNaN(fromHalf(got))).toBe(true);
      else expect(got).toBe(expected);
    }
  });
});
