/** The two Y-up sphere scenes: a material sweep row and a single chrome sphere. */
import type { Vec3 } from './math.ts';
import { mulberry32 } from './prng.ts';
import { fibonacciSphere, hexSpacing } from './sampling.ts';
import { type BuiltScene, type SceneMaterial, type SceneSphere, SceneBuilder, fmt, materialComment } from './scene.ts';

/** Surfel σ as a fraction of the nearest-neighbour sample spacing (neighbours overlap → opaque, hole-free). */
export const SPHERE_SIGMA_FACTOR = 0.75;
/** Activated opacity of every sphere surfel. */
export const SPHERE_OPACITY = 0.95;

export const SPHERE_ROW = {
  count: 6,
  radius: 0.5,
  /** Centre-to-centre distance along +X; the row is centred on the origin (y = z = 0). */
  pitch: 1.25,
  splatsPerSphere: 3000,
  /** Roughness runs linearly 0.05 → 1 from sphere 0 (−X end) to sphere 5 (+X end). */
  roughness: [0.05, 1] as const,
  /**
   * Reflectance runs linearly 1 → 0 (sphere 0 = mirror, sphere 5 = matte). NOTE: the brief's literal text says
   * "reflectance 0 → 1" but also "from mirror to matte"; a mirror needs reflectance 1, so the sweep follows
   * "mirror to matte". Flip these two numbers to get the other order.
   */
  reflectance: [1, 0] as const,
  albedo: [0.9, 0.9, 0.9] as const,
  baseColor: [0.5, 0.5, 0.5] as const,
  seed: 0x5f3759df,
} as const;

function lerp(a: number, b: number, t: number): number {
  return a + (b - a) * t;
}

/** Per-sphere materials of spheres.ply (exact values before the [1e-4, 1 − 1e-4] clamp). */
export function sphereRowMaterials(): SceneMaterial[] {
  const { count, roughness, reflectance, albedo, baseColor } = SPHERE_ROW;
  return Array.from({ length: count }, (_, i) => {
    const t = i / Math.max(1, count - 1);
    return {
      name: `sphere-${i}`,
      baseColor,
      albedo,
      roughness: Number(lerp(roughness[0], roughness[1], t).toFixed(6)),
      reflectance: Number(lerp(reflectance[0], reflectance[1], t).toFixed(6)),
    };
  });
}

export function sphereRowCenters(): Vec3[] {
  const { count, pitch } = SPHERE_ROW;
  return Array.from({ length: count }, (_, i): Vec3 => [(i - (count - 1) / 2) * pitch, 0, 0]);
}

function addSphere(
  builder: SceneBuilder,
  center: Vec3,
  radius: number,
  count: number,
  material: number,
  rng: () => number,
): number {
  const sigma = SPHERE_SIGMA_FACTOR * hexSpacing(4 * Math.PI * radius * radius, count);
  for (const s of fibonacciSphere(center, radius, count)) {
    builder.add({ position: s.position, normal: s.normal, sigma, twist: rng() * 2 * Math.PI, material });
  }
  return sigma;
}

/** spheres.ply: six spheres along +X (Y-up), mirror → matte. */
export function buildSpheresScene(): BuiltScene {
  const materials = sphereRowMaterials();
  const centers = sphereRowCenters();
  const builder = new SceneBuilder(materials, SPHERE_OPACITY);
  const rng = mulberry32(SPHERE_ROW.seed);
  const spheres: SceneSphere[] = [];
  let sigma = 0;
  centers.forEach((center, i) => {
    builder.beginPart(materials[i].name);
    const first = builder.count;
    sigma = addSphere(builder, center, SPHERE_ROW.radius, SPHERE_ROW.splatsPerSphere, i, rng);
    spheres.push({
      center,
      radius: SPHERE_ROW.radius,
      material: materials[i].name,
      firstSplat: first,
      splats: builder.count - first,
    });
  });
  const comments = [
    `Y-up; ${SPHERE_ROW.count} spheres radius ${SPHERE_ROW.radius} along +X, pitch ${SPHERE_ROW.pitch}, centred on the origin`,
    `roughness ${SPHERE_ROW.roughness[0]} -> ${SPHERE_ROW.roughness[1]}, reflectance ${SPHERE_ROW.reflectance[0]} -> ${SPHERE_ROW.reflectance[1]} (linear, sphere 0 at -X = mirror, last at +X = matte)`,
    `${SPHERE_ROW.splatsPerSphere} tangent surfels per sphere (Fibonacci lattice), sigma ${fmt(sigma)}, opacity ${SPHERE_OPACITY}`,
    ...materials.map((m, i) => `sphere ${i} centre (${centers[i].map(fmt).join(', ')}): ${materialComment(m)}`),
  ];
  return builder.build({
    name: 'spheres',
    title: 'Material sweep: six spheres from mirror to matte',
    upAxis: 'y',
    comments,
    notes: [
      'Y-up. Sphere i (i = 0..5, from -X to +X) has roughness 0.05 + 0.19 i and reflectance 1 - 0.2 i.',
      'Albedo (ori_color, the F0 tint) is light grey 0.9 on every sphere; base colour (SH DC) is mid grey 0.5.',
      'Surfel normals are exact: the quaternion local +Z is (p - centre) / radius.',
      'Values outside [1e-4, 1 - 1e-4] are clamped before the logit (reflectance 1 is stored as logit(0.9999)).',
    ],
    spheres,
  });
}

export const CHROME_SPHERE = {
  radius: 1,
  center: [0, 0, 0] as Vec3,
  splats: 12000,
  material: {
    name: 'chrome',
    baseColor: [0.02, 0.02, 0.02],
    albedo: [0.95, 0.95, 0.95],
    roughness: 0.02,
    reflectance: 1,
  } satisfies SceneMaterial,
  seed: 0x0c4e0e5,
} as const;

/** chrome-sphere.ply: one mirror sphere of radius 1 at the origin (Y-up). */
export function buildChromeSphereScene(): BuiltScene {
  const { material, center, radius, splats } = CHROME_SPHERE;
  const builder = new SceneBuilder([material], SPHERE_OPACITY);
  builder.beginPart('sphere');
  const sigma = addSphere(builder, center, radius, splats, 0, mulberry32(CHROME_SPHERE.seed));
  return builder.build({
    name: 'chrome-sphere',
    title: 'Chrome sphere: one mirror ball',
    upAxis: 'y',
    comments: [
      `Y-up; one sphere radius ${radius} at the origin, ${splats} tangent surfels (Fibonacci lattice), sigma ${fmt(sigma)}, opacity ${SPHERE_OPACITY}`,
      materialComment(material),
    ],
    notes: [
      'A mirror probe: reflectance 1 (stored as logit(0.9999)), roughness 0.02, albedo 0.95 grey, base colour near black (0.02).',
      'Surfel normals are exact: the quaternion local +Z is p / radius.',
    ],
    spheres: [{ center, radius, material: material.name, firstSplat: 0, splats: builder.count }],
  });
}
