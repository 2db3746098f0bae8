/**
 * The name of a view for a screen reader's live region ("front", "left side, from above", "top"), from the orbit's
 * θ (0 = the front, positive = the camera turned to its right round the object, so 90° shows the object's right
 * side as seen from its front) and φ (from the up axis).
 */
export function describeView(theta: number, phi: number): string {
  const deg = (r: number) => (r * 180) / Math.PI;
  const polar = deg(phi);
  if (polar < 25) return 'top';
  if (polar > 155) return 'bottom';
  // θ folded into (−180°, 180°].
  let azimuth = deg(theta) % 360;
  if (azimuth > 180) azimuth -= 360;
  if (azimuth <= -180) azimuth += 360;
  const side =
    Math.abs(azimuth) <= 45 ? 'front' : Math.abs(azimuth) >= 135 ? 'back' : azimuth > 0 ? 'right side' : 'left side';
  if (polar < 60) return `${side}, from above`;
  if (polar > 120) return `${side}, from below`;
  return side;
}
