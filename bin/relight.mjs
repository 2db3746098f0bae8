#!/usr/bin/env node
// The `relight` command. Runs the TypeScript sources through tsx, so a checkout needs no build step.
import { register } from 'tsx/esm/api';

register();
const { main } = await import('../src/cli/relight.ts');
process.exitCode = await main(process.argv.slice(2));
