/**
 * The most splats any reader accepts from one file: a guard against hostile headers (a count that would allocate
 * gigabytes), checked before any row is read, and the ceiling of the viewer's default splat budget. In its own
 * module so that the main thread's budget does not pull the readers into its bundle.
 */
export const DEFAULT_MAX_SPLATS = 16 * 1024 * 1024;
