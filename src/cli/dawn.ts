// Dawn for the CLI's GPU commands. `webgpu` is an optional peer dependency of the package (inspect, hdr and a
// convert without its check renders never need it), so its absence is one line naming the install, not a stack.

export type DawnNode = typeof import('../node/dawn-node.ts');

/** Thrown when `webgpu` is not installed; the CLI prints the message and exits with status 2. */
export class MissingDawnError extends Error {}

function isMissingWebgpu(e: unknown): boolean {
  const code = (e as { code?: unknown } | null)?.code;
  return (
    (code === 'ERR_MODULE_NOT_FOUND' || code === 'MODULE_NOT_FOUND') &&
    e instanceof Error &&
    /['"]webgpu['"]/.test(e.message)
  );
}

/** src/node/dawn-node.ts, loaded on first use; `command` names what needed it in the message. */
export async function loadDawn(command: string): Promise<DawnNode> {
  try {
    return await import('../node/dawn-node.ts');
  } catch (e) {
    if (!isMissingWebgpu(e)) throw e;
    throw new MissingDawnError(
      `relight: ${command} draws on the GPU through Dawn, the optional peer dependency \`webgpu\`, which is not installed: run \`npm install webgpu\``,
    );
  }
}
