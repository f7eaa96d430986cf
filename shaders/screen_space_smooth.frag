// Screen-space fluid, depth smoothing along one axis (run along x, then y). Gaussian in screen
// space with a standard deviation of `sigma_radii` drawn particle radii at the pixel's depth
// (ScreenSpaceSettings says how it was chosen), and either
//  - bilateral (van der Laan, Green & Sainz 2009, the simple baseline): a second Gaussian on the
//    depth difference, or
//  - narrow-range (Truong & Yuksel 2018): samples nearer than the centre by more than the range
//    are left out, samples farther are clamped to the range, so silhouettes stay sharp without
//    the bilateral's staircase.
uniform sampler2D depth_in;  // eye depth; no fluid: 0 (smoothed) or kNoFluid (raw)
uniform ivec2 direction;
uniform float world_radius;  // the particle radius, metres
uniform float pixels_per_metre_at_unit_depth;  // viewport_height * P[1][1] / 2
uniform int max_half_width;
uniform bool narrow_range;
uniform float sigma_radii;
out float eye_depth;

void main() {
  ivec2 here = ivec2(gl_FragCoord.xy);
  float z = texelFetch(depth_in, here, 0).r;
  if (!is_fluid(z)) {
    eye_depth = 0.0;
    return;
  }
  float sigma = max(sigma_radii * world_radius * pixels_per_metre_at_unit_depth / z, 0.5);
  int half_width = min(int(ceil(2.0 * sigma)), max_half_width);
  float range = 1.0 * world_radius;
  ivec2 size = textureSize(depth_in, 0);
  float sum = 0.0, weights = 0.0;
  for (int k = -half_width; k <= half_width; ++k) {
    ivec2 at = here + k * direction;
    if (any(lessThan(at, ivec2(0))) || any(greaterThanEqual(at, size))) continue;  // off the image: no sample
    float s = texelFetch(depth_in, at, 0).r;
    if (!is_fluid(s)) continue;
    float w = exp(-0.5 * float(k * k) / (sigma * sigma));
    if (narrow_range) {
      if (s < z - range) continue;
      s = min(s, z + range);
    } else {
      float d = (s - z) / range;
      w *= exp(-0.5 * d * d);
    }
    sum += w * s;
    weights += w;
  }
  eye_depth = sum / weights;
}
