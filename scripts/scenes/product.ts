/**
 * product.ply: a stylised glossy sports-coupe, Z-up, front towards +X, wheels on the z = 0 ground plane.
 * Every part is an analytic surface with an exact normal (superellipsoids with an analytic taper/shear,
 * elliptic tori, cylinders, discs, spherical caps). Parts are trimmed against each other with their implicit
 * functions so only the visible outer skin is kept, then sampled with Poisson-disk thinning.
 */
import { type Vec3, normalize } from './math.ts';
import { mulberry32 } from './prng.ts';
import {
  type Candidate,
  type ParametricSurface,
  areaTable,
  hexSpacing,
  poissonThin,
  sampleSurface,
} from './sampling.ts';
import { type BuiltScene, type SceneMaterial, SceneBuilder, fmt, materialComment } from './scene.ts';

export const PRODUCT_MATERIALS = [
  { name: 'paint', baseColor: [0.62, 0.05, 0.06], albedo: [0.8, 0.1, 0.1], roughness: 0.15, reflectance: 0.6 },
  { name: 'glass', baseColor: [0.04, 0.05, 0.06], albedo: [0.08, 0.09, 0.1], roughness: 0.05, reflectance: 0.9 },
  { name: 'rubber', baseColor: [0.035, 0.035, 0.035], albedo: [0.05, 0.05, 0.05], roughness: 0.9, reflectance: 0.05 },
  { name: 'chrome', baseColor: [0.7, 0.7, 0.7], albedo: [0.9, 0.9, 0.9], roughness: 0.1, reflectance: 1 },
  { name: 'trim', baseColor: [0.04, 0.04, 0.045], albedo: [0.06, 0.06, 0.06], roughness: 0.6, reflectance: 0.1 },
  { name: 'headlight', baseColor: [0.9, 0.9, 0.85], albedo: [0.95, 0.95, 0.95], roughness: 0.05, reflectance: 0.7 },
  { name: 'taillight', baseColor: [0.7, 0.04, 0.04], albedo: [0.9, 0.1, 0.1], roughness: 0.1, reflectance: 0.5 },
] as const satisfies readonly SceneMaterial[];

type MaterialName = (typeof PRODUCT_MATERIALS)[number]['name'];
const MAT: Record<MaterialName, number> = Object.fromEntries(PRODUCT_MATERIALS.map((m, i) => [m.name, i])) as Record<
  MaterialName,
  number
>;

/** Shape parameters (world units, Z-up, +X = front). */
export const CAR = {
  /** Poisson-disk radius: no two splats closer than this. */
  minSpacing: 0.024,
  /** σ = factor × the part's equivalent hexagonal spacing. */
  sigmaFactor: 0.75,
  opacity: 0.96,
  candidatesPerArea: 13000,
  seed: 0xc0ffee,
  body: { center: [0, 0, 0.56] as Vec3, a: 1.65, b: 0.76, h: 0.28, e1: 0.3, e2: 0.3, taper: 0, shear: 0 },
  cabin: { center: [-0.15, 0, 0.82] as Vec3, a: 0.95, b: 0.62, h: 0.32, e1: 0.25, e2: 0.5, taper: 0.45, shear: 0.15 },
  wheel: {
    x: 1.05,
    y: 0.68,
    /** Wheel centre height = tyre outer radius, so the tyres touch z = 0. */
    z: 0.34,
    /** Tyre = elliptic torus: tube centre radius, radial and axial semi-axes of the tube. */
    tubeRadius: 0.23,
    tubeRadial: 0.11,
    tubeAxial: 0.12,
    /** Chrome hub cap: spherical cap of this sphere radius, base radius and apex offset from the wheel centre (along ±Y). */
    capSphere: 0.35,
    capBase: 0.19,
    capApex: 0.1,
  },
  well: { radius: 0.39, innerY: 0.46, outerY: 0.86 },
} as const;

interface SuperEllipsoidSpec {
  readonly center: Vec3;
  readonly a: number;
  readonly b: number;
  readonly h: number;
  readonly e1: number;
  readonly e2: number;
  /** x-extent shrinks by this fraction towards the top (1 − taper·qz/h). */
  readonly taper: number;
  /** x shift per unit height (leans the top back for shear > 0). */
  readonly shear: number;
}

function spow(x: number, e: number): number {
  return Math.sign(x) * Math.abs(x) ** e;
}

/**
 * Superellipsoid F(q) = (|qx/a|^(2/e2) + |qy/b|^(2/e2))^(e2/e1) + |qz/h|^(2/e1) = 1 in local coordinates
 * q = T(p): qz = pz − cz, s = 1 − taper·qz/h, qx = (px − cx − shear·qz)/s, qy = py − cy.
 * Parametrised radially (direction from azimuth/elevation, scaled onto F = 1), which is smooth even for boxy
 * exponents; the normal is the exact world gradient Jᵀ·∇_q F.
 */
export class SuperEllipsoid implements ParametricSurface {
  constructor(readonly spec: SuperEllipsoidSpec) {}

  private local(p: Vec3): { qx: number; qy: number; qz: number; s: number } {
    const { center, h, taper, shear } = this.spec;
    const qz = p[2] - center[2];
    const s = 1 - (taper * qz) / h;
    return { qx: (p[0] - center[0] - shear * qz) / s, qy: p[1] - center[1], qz, s };
  }

  private f(qx: number, qy: number, qz: number): number {
    const { a, b, h, e1, e2 } = this.spec;
    const A = Math.abs(qx / a) ** (2 / e2) + Math.abs(qy / b) ** (2 / e2);
    return A ** (e2 / e1) + Math.abs(qz / h) ** (2 / e1);
  }

  /** Implicit value at a world point: < 1 inside. */
  value(p: Vec3): number {
    const { qx, qy, qz } = this.local(p);
    return this.f(qx, qy, qz);
  }

  point(u: number, v: number): Vec3 {
    const { center, a, b, h, e1, taper, shear } = this.spec;
    const w = 2 * Math.PI * u - Math.PI;
    const eta = Math.PI * (v - 0.5);
    const dx = a * Math.cos(eta) * Math.cos(w);
    const dy = b * Math.cos(eta) * Math.sin(w);
    const dz = h * Math.sin(eta);
    const t = this.f(dx, dy, dz) ** (-e1 / 2);
    const qx = t * dx;
    const qy = t * dy;
    const qz = t * dz;
    const s = 1 - (taper * qz) / h;
    return [center[0] + qx * s + shear * qz, center[1] + qy, center[2] + qz];
  }

  normalAt(p: Vec3): Vec3 {
    const { a, b, h, e1, e2, taper, shear } = this.spec;
    const { qx, qy, qz, s } = this.local(p);
    const A = Math.abs(qx / a) ** (2 / e2) + Math.abs(qy / b) ** (2 / e2);
    let gx = 0;
    let gy = 0;
    if (A > 1e-300) {
      const k = A ** (e2 / e1 - 1);
      gx = (k * spow(qx / a, 2 / e2 - 1)) / a;
      gy = (k * spow(qy / b, 2 / e2 - 1)) / b;
    }
    const gz = spow(qz / h, 2 / e1 - 1) / h;
    if (gx === 0 && gy === 0 && gz === 0) return [0, 0, Math.sign(qz) || 1];
    return normalize([gx / s, gy, (gx * ((qx * taper) / h - shear)) / s + gz]);
  }

  normal(u: number, v: number): Vec3 {
    return this.normalAt(this.point(u, v));
  }
}

/** Axis-along-Y helpers for the wheels: world = (cx + r·cos φ, cy + y, cz + r·sin φ). */
function aroundY(c: Vec3, r: number, phi: number, y: number): Vec3 {
  return [c[0] + r * Math.cos(phi), c[1] + y, c[2] + r * Math.sin(phi)];
}

/** Tyre: elliptic torus about the Y axis through c. */
function tyre(c: Vec3): ParametricSurface {
  const { tubeRadius: R, tubeRadial: ra, tubeAxial: rb } = CAR.wheel;
  return {
    point: (u, v) => {
      const phi = 2 * Math.PI * u;
      const th = 2 * Math.PI * v;
      return aroundY(c, R + ra * Math.cos(th), phi, rb * Math.sin(th));
    },
    normal: (u, v) => {
      const phi = 2 * Math.PI * u;
      const th = 2 * Math.PI * v;
      // Ellipse (ra cos θ, rb sin θ) has normal ∝ (rb cos θ, ra sin θ).
      const nr = rb * Math.cos(th);
      const ny = ra * Math.sin(th);
      return normalize([nr * Math.cos(phi), ny, nr * Math.sin(phi)]);
    },
  };
}

/** Chrome hub cap: a spherical cap whose apex points outwards (towards side·Y). */
function hubCap(c: Vec3, side: number): ParametricSurface {
  const { capSphere: Rs, capBase, capApex } = CAR.wheel;
  const maxAngle = Math.asin(capBase / Rs);
  const sc: Vec3 = [c[0], c[1] + side * (capApex - Rs), c[2]];
  const dir = (u: number, v: number): Vec3 => {
    const phi = 2 * Math.PI * u;
    const al = v * maxAngle;
    return [Math.sin(al) * Math.cos(phi), side * Math.cos(al), Math.sin(al) * Math.sin(phi)];
  };
  return {
    point: (u, v) => {
      const d = dir(u, v);
      return [sc[0] + Rs * d[0], sc[1] + Rs * d[1], sc[2] + Rs * d[2]];
    },
    normal: dir,
  };
}

/** Wheel-well lining: inside of a cylinder about Y; normal points to the axis (into the well, towards the wheel). */
function wellCylinder(c: Vec3, side: number): ParametricSurface {
  const { radius, innerY, outerY } = CAR.well;
  return {
    point: (u, v) => aroundY([c[0], 0, c[2]], radius, 2 * Math.PI * u, side * (innerY + v * (outerY - innerY))),
    normal: (u) => {
      const phi = 2 * Math.PI * u;
      return [-Math.cos(phi), 0, -Math.sin(phi)];
    },
  };
}

/** Inner wall of a wheel well: disc at |y| = innerY facing outwards (side·Y). */
function wellWall(c: Vec3, side: number): ParametricSurface {
  const { radius, innerY } = CAR.well;
  return {
    point: (u, v) => aroundY([c[0], 0, c[2]], radius * v, 2 * Math.PI * u, side * innerY),
    normal: () => [0, side, 0],
  };
}

interface PartSpec {
  readonly name: string;
  readonly surface: ParametricSurface;
  /** Keep a candidate only if this returns true. */
  readonly keep: (p: Vec3) => boolean;
  readonly material: (p: Vec3, n: Vec3) => number;
}

function bodyMaterial(p: Vec3, n: Vec3): number {
  const ay = Math.abs(p[1]);
  if (n[2] < -0.6) return MAT.trim; // underside
  if (n[0] > 0.55 && p[0] > 0) {
    if (ay > 0.4 && ay < 0.66 && p[2] > 0.62 && p[2] < 0.76) return MAT.headlight;
    if (ay < 0.32 && p[2] > 0.38 && p[2] < 0.6) return MAT.trim; // grille
  }
  if (n[0] < -0.55 && p[0] < 0) {
    if (ay > 0.42 && ay < 0.68 && p[2] > 0.64 && p[2] < 0.78) return MAT.taillight;
    if (p[2] < 0.44) return MAT.trim; // rear diffuser
  }
  return MAT.paint;
}

function cabinMaterial(p: Vec3, n: Vec3): number {
  if (p[2] < 0.87 || p[2] > 1.08) return MAT.paint; // roof and the cabin's lower edge
  if (Math.abs(n[0]) > 0.3 && Math.abs(n[1]) > 0.3) return MAT.paint; // A/C pillars at the rounded corners
  if (Math.abs(n[1]) > 0.6 && Math.abs(p[0] - -0.2) < 0.045) return MAT.paint; // B pillar
  return MAT.glass;
}

/** Builds product.ply in memory. */
export function buildProductScene(): BuiltScene {
  const body = new SuperEllipsoid(CAR.body);
  const cabin = new SuperEllipsoid(CAR.cabin);
  const { x: wx, y: wy, z: wz } = CAR.wheel;
  const wheels: { name: string; center: Vec3; side: number }[] = [];
  for (const [fx, label] of [
    [1, 'front'],
    [-1, 'rear'],
  ] as const) {
    for (const [side, sl] of [
      [-1, 'left'],
      [1, 'right'],
    ] as const) {
      wheels.push({ name: `${label}-${sl}`, center: [fx * wx, side * wy, wz], side });
    }
  }
  const inWell = (p: Vec3) =>
    Math.abs(p[1]) > CAR.well.innerY &&
    wheels.some((w) => (p[0] - w.center[0]) ** 2 + (p[2] - w.center[2]) ** 2 < CAR.well.radius ** 2);
  const insideBody = (p: Vec3) => body.value(p) < 1;

  const parts: PartSpec[] = [
    { name: 'body', surface: body, keep: (p) => cabin.value(p) >= 1 && !inWell(p), material: bodyMaterial },
    { name: 'cabin', surface: cabin, keep: (p) => body.value(p) >= 1, material: cabinMaterial },
  ];
  for (const w of wheels) {
    parts.push({ name: `tyre-${w.name}`, surface: tyre(w.center), keep: () => true, material: () => MAT.rubber });
    parts.push({
      name: `hubcap-${w.name}`,
      surface: hubCap(w.center, w.side),
      keep: () => true,
      material: () => MAT.chrome,
    });
  }
  for (const w of wheels) {
    parts.push({
      name: `well-${w.name}`,
      surface: wellCylinder(w.center, w.side),
      keep: insideBody,
      material: () => MAT.trim,
    });
    parts.push({
      name: `wellwall-${w.name}`,
      surface: wellWall(w.center, w.side),
      keep: insideBody,
      material: () => MAT.trim,
    });
  }

  const rng = mulberry32(CAR.seed);
  // Area-proportional candidates per part, trimmed against the other parts, then Poisson-disk thinned together.
  const candidates: Candidate[] = [];
  const keptArea: number[] = [];
  parts.forEach((part, tag) => {
    const table = areaTable(part.surface);
    const n = Math.ceil(table.area * CAR.candidatesPerArea);
    const raw = sampleSurface(part.surface, table, n, rng, tag);
    const kept = raw.filter((c) => part.keep(c.position));
    keptArea.push((table.area * kept.length) / Math.max(1, raw.length));
    candidates.push(...kept);
  });
  const thinned = poissonThin(candidates, CAR.minSpacing, rng);

  const builder = new SceneBuilder(PRODUCT_MATERIALS, CAR.opacity);
  const sigmas: number[] = [];
  parts.forEach((part, tag) => {
    const mine = thinned.filter((c) => c.tag === tag);
    builder.beginPart(part.name);
    if (mine.length === 0) return;
    const sigma = CAR.sigmaFactor * hexSpacing(keptArea[tag], mine.length);
    sigmas.push(sigma);
    for (const c of mine) {
      builder.add({
        position: c.position,
        normal: c.normal,
        sigma,
        twist: rng() * 2 * Math.PI,
        material: part.material(c.position, c.normal),
      });
    }
  });

  const lo = [0, 1, 2].map((k) => Math.min(...thinned.map((c) => c.position[k])));
  const hi = [0, 1, 2].map((k) => Math.max(...thinned.map((c) => c.position[k])));
  const size = [0, 1, 2].map((k) => (hi[k] - lo[k]).toFixed(2));
  const dims = `${size[0]} long (X) x ${size[1]} wide (Y) x ${size[2]} tall (Z), z from ${lo[2].toFixed(3)}`;
  return builder.build({
    name: 'product',
    title: 'Product shot: stylised glossy red coupe (Z-up)',
    upAxis: 'z',
    comments: [
      `Z-up, front towards +X, tyres touch z = 0; ${dims}`,
      `parts: superellipsoid body + tapered cabin, 4 elliptic-torus tyres, chrome spherical hub caps, wheel wells; exact analytic normals`,
      `Poisson-disk sampling, min spacing ${CAR.minSpacing}, sigma ${fmt(Math.min(...sigmas))}..${fmt(Math.max(...sigmas))}, opacity ${CAR.opacity}`,
      ...PRODUCT_MATERIALS.map((m) => materialComment(m)),
    ],
    notes: [
      `Z-up (data frame), front towards +X, wheels on z = 0; ${dims}.`,
      'Materials: red metallic-look paint (body, roof, pillars), dark glass (windows), rubber tyres, chrome hub caps, black trim (grille, underside, wheel wells, rear diffuser), headlights, red taillights.',
      'Every surfel normal is the exact analytic outward normal of its part (superellipsoid gradient, torus, cylinder, disc, sphere cap).',
    ],
  });
}
