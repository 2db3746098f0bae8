/** WGSL files by their path below shaders/ ("common/quaternion.wgsl"). */
export type ShaderSources = Readonly<Record<string, string>>;

const INCLUDE = /^[ \t]*#include\s+"([^"]+)"[ \t]*$/gm;

/**
 * Minimal WGSL module system: `#include "common/x.wgsl"` lines are replaced by that file (each file at most
 * once per shader, so shared helpers can include each other), and a generated prelude of constants
 * (layouts defined in TS) goes first. Shared files hold functions, structs and constants, never bindings.
 */
export function composeWgsl(entry: string, sources: ShaderSources, prelude = ''): string {
  const included = new Set<string>();
  const stack: string[] = [];
  const expand = (name: string): string => {
    if (stack.includes(name)) throw new Error(`WGSL include cycle: ${[...stack, name].join(' → ')}`);
    const source = sources[name];
    if (source === undefined) {
      throw new Error(
        `WGSL source "${name}" not found${stack.length ? ` (included from ${stack[stack.length - 1]})` : ''}`,
      );
    }
    included.add(name);
    stack.push(name);
    const body = source.replace(INCLUDE, (_, dep: string) =>
      included.has(dep) ? `// (${dep} already included)` : expand(dep),
    );
    stack.pop();
    return `// ---- ${name}\n${body}`;
  };
  return `${prelude}\n${expand(entry)}`;
}
