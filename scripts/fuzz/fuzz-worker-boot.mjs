// Starts the fuzz worker (TypeScript) in a worker thread: Node 20 does not carry the parent's `--import tsx`
// loader into workers, so the thread registers tsx itself before importing it.
import { register } from 'tsx/esm/api';

register();
await import('./fuzz-worker.ts');
