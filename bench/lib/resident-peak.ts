import { readFileSync } from 'node:fs';

/** Peak resident bytes of this process since exec, or since its last reset (Linux /proc/self/status VmHWM). */
export function residentPeak(): number {
  const kb = /VmHWM:\s+(\d+) kB/.exec(readFileSync('/proc/self/status', 'utf8'))?.[1];
  if (!kb) throw new Error('residentPeak: no VmHWM in /proc/self/status (Linux only)');
  return Number(kb) * 1024;
}
