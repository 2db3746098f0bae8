// The demo shop's products: what the page says about each scene it offers (title, price, description) and the
// hotspots placed on it. Every `src` here must exist on a fresh clone after `npm start`: the generated scenes come
// from scripts/prepare-demo-assets.mjs, the guitar capture is committed (public/captures/guitar.spz). The demo's
// page test loads each one.

/** An annotation on the product, in the scene file's own coordinates (units and axes as stored). */
export interface Hotspot {
  readonly id: string;
  readonly label: string;
  readonly position: readonly [number, number, number];
  readonly normal: readonly [number, number, number];
}

export interface Product {
  /** The scene URL, relative to the page. */
  readonly src: string;
  readonly title: string;
  /** Shown as written (the shop's currency formatting). */
  readonly price: string;
  readonly description: string;
  /** The viewer's `alt`: what a screen reader says the view shows. */
  readonly alt: string;
  readonly hotspots: readonly Hotspot[];
}

export const PRODUCTS: readonly Product[] = [
  {
    src: 'scenes/product.ply',
    title: 'Coupe, cherry red',
    price: '€ 49.00',
    description:
      'A 1:18 die-cast coupe in a deep cherry lacquer, with chrome hub caps and tinted glass. Choose a room below and the reflections on the paint follow its light.',
    alt: 'A red coupe, relit under the chosen environment',
    // The coupe is Z-up, front towards +X, wheels on z = 0 (scripts/scenes/product.ts: CAR).
    hotspots: [
      { id: 'paint', label: 'Cherry lacquer, four coats', position: [1.1, 0, 0.8], normal: [0, 0, 1] },
      { id: 'hub-cap', label: 'Chrome hub caps', position: [1.05, -0.78, 0.34], normal: [0, -1, 0] },
      { id: 'glass', label: 'Tinted glass roof', position: [-0.15, 0, 1.14], normal: [0, 0, 1] },
    ],
  },
  {
    src: 'scenes/spheres.ply',
    title: 'Finish sample set',
    price: '€ 12.00',
    description:
      'Seven finishes side by side, from matte to mirror, so you can see how each one takes the light before you order.',
    alt: 'A row of material sample spheres, relit under the chosen environment',
    hotspots: [],
  },
  {
    src: 'scenes/chrome-sphere.ply',
    title: 'Chrome sphere',
    price: '€ 19.00',
    description: 'A mirror-polished steel ball for the desk. It shows the whole room it stands in.',
    alt: 'A chrome sphere reflecting the chosen environment',
    hotspots: [],
  },
  {
    src: 'captures/guitar.spz',
    title: 'Acoustic guitar',
    price: '€ 289.00',
    description:
      'A real photo capture of the guitar in the workshop. Its colours are the ones captured on the day, so it does not relight.',
    alt: 'An acoustic guitar, as captured',
    hotspots: [],
  },
];
