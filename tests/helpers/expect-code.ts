import { expect } from 'vitest';
import { RelightError } from '../../src/errors.ts';

/** Checks that `e` is a RelightError with `code` and a one-line message; returns it. */
function checked(e: unknown, code: string): RelightError {
  expect(e).toBeInstanceOf(RelightError);
  expect((e as RelightError).code).toBe(code);
  expect((e as RelightError).message).not.toContain('\n');
  return e as RelightError;
}

/** Runs `fn`, expecting a RelightError with `code` and a one-line message; returns the error. */
export function expectCode(fn: () => unknown, code: string): RelightError {
  try {
    fn();
  } catch (e) {
    return checked(e, code);
  }
  throw new Error(`expected a RelightError with code ${code}`);
}

/** As `expectCode`, for an async call (the format readers): awaits `fn` and checks the rejection. */
export async function expectCodeAsync(fn: () => Promise<unknown>, code: string): Promise<RelightError> {
  try {
    await fn();
  } catch (e) {
    return checked(e, code);
  }
  throw new Error(`expected a RelightError with code ${code}`);
}
