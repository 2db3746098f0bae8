// `node --import tsx scripts/write-custom-elements.ts`: writes custom-elements.json from the element's vocabulary
// (src/ui/element-attributes.ts, src/viewer/options.ts). tests/ui/custom-elements.test.ts fails when it is stale.
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { customElementsManifest } from '../src/ui/custom-elements-manifest.ts';

const out = join(import.meta.dirname, '..', 'custom-elements.json');
writeFileSync(out, `${JSON.stringify(customElementsManifest(), null, 2)}\n`);
process.stdout.write(`wrote ${out}\n`);
