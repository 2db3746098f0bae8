// Real spherical-harmonics basis of bands 1…3 in the order and sign convention of the 3DGS reference
// (utils/sh_utils.py, forward.cu computeColorFromSH); band 0 is already folded into the record's colour.
// basis[k] multiplies the (k+1)-th higher coefficient triplet of a splat (f_rest in the file, coefficient-major).

const SH_C1: f32 = 0.4886025119029199;
const SH_C2 = array<f32, 5>(1.0925484305920792, -1.0925484305920792, 0.31539156525252005, -1.0925484305920792, 0.5462742152960396);
const SH_C3 = array<f32, 7>(-0.5900435899266435, 2.890611442640554, -0.4570457994644658, 0.3731763325901154, -0.4570457994644658, 1.445305721320277, -0.5900435899266435);

fn sh_basis(d: vec3f) -> array<f32, 15> {
  let x = d.x; let y = d.y; let z = d.z;
  let xx = x * x; let yy = y * y; let zz = z * z;
  var b: array<f32, 15>;
  b[0] = -SH_C1 * y;
  b[1] = SH_C1 * z;
  b[2] = -SH_C1 * x;
  b[3] = SH_C2[0] * x * y;
  b[4] = SH_C2[1] * y * z;
  b[5] = SH_C2[2] * (2.0 * zz - xx - yy);
  b[6] = SH_C2[3] * x * z;
  b[7] = SH_C2[4] * (xx - yy);
  b[8] = SH_C3[0] * y * (3.0 * xx - yy);
  b[9] = SH_C3[1] * x * y * z;
  b[10] = SH_C3[2] * y * (4.0 * zz - xx - yy);
  b[11] = SH_C3[3] * z * (2.0 * zz - 3.0 * xx - 3.0 * yy);
  b[12] = SH_C3[4] * x * (4.0 * zz - xx - yy);
  b[13] = SH_C3[5] * z * (xx - yy);
  b[14] = SH_C3[6] * x * (xx - 3.0 * yy);
  return b;
}
