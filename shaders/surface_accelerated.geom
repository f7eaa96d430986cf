// Accelerated pipeline: marching cubes of one active cell from the field lattice (R32F 3D
// texture, evaluated once per lattice point); normals from central differences of the lattice.
layout(points) in;
layout(triangle_strip, max_vertices = MAX_VERTICES) out;

flat in uint vertex_cell[];
uniform sampler3D field_texture;
uniform ivec3 lattice_points;
uniform vec3 lattice_origin;
uniform float lattice_spacing;

float field_at(ivec3 p) { return texelFetch(field_texture, p, 0).r; }

vec3 gradient_at(ivec3 p) {
  vec3 g;
  for (int axis = 0; axis < 3; ++axis) {
    ivec3 lo = p, hi = p;
    lo[axis] = max(0, p[axis] - 1);
    hi[axis] = min(lattice_points[axis] - 1, p[axis] + 1);
    int steps = hi[axis] - lo[axis];
    g[axis] = steps == 0 ? 0.0 : (field_at(hi) - field_at(lo)) / (float(steps) * lattice_spacing);
  }
  return g;
}

void main() {
  ivec3 cells = lattice_points - 1;
  int c = int(vertex_cell[0]);
  ivec3 base = ivec3(c % cells.x, (c / cells.x) % cells.y, c / (cells.x * cells.y));
  float f[8];
  vec3 g[8];
  for (int i = 0; i < 8; ++i) f[i] = field_at(base + ivec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  int cube_case = cell_case(f);
  if (cube_case == 0 || cube_case == 255) return;
  for (int i = 0; i < 8; ++i) g[i] = gradient_at(base + ivec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  emit_cell(cube_case, f, g, lattice_origin, base, lattice_spacing);
}
