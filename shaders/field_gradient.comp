// GPU field pass, step 2: value and gradient per lattice point into the RGBA32F texture the
// marching-cubes geometry shader reads — FieldLattice::gradient's differences: central inside,
// one-sided on the faces, zero along an axis of one point.
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

uniform samplerBuffer value_texture;  // R32F over the value buffer (see field_value.comp)
layout(rgba32f, binding = 0) uniform writeonly image3D field_image;

uniform ivec3 lattice_points;
uniform float lattice_spacing;

float value_at(ivec3 p) {
  return texelFetch(value_texture, p.x + lattice_points.x * (p.y + lattice_points.y * p.z)).r;
}

void main() {
  ivec3 p = ivec3(gl_GlobalInvocationID);
  if (any(greaterThanEqual(p, lattice_points))) return;
  vec3 g;
  for (int a = 0; a < 3; ++a) {
    ivec3 lo = p;
    ivec3 hi = p;
    lo[a] = max(0, p[a] - 1);
    hi[a] = min(lattice_points[a] - 1, p[a] + 1);
    int steps = hi[a] - lo[a];
    precise float difference = value_at(hi) - value_at(lo);
    precise float run = float(steps) * lattice_spacing;
    precise float slope = difference / run;
    g[a] = steps == 0 ? 0.0 : slope;
  }
  imageStore(field_image, p, vec4(value_at(p), g));
}
