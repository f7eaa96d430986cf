// Accelerated pipeline: marching cubes of one active cell from the field lattice (RGBA32F 3D
// texture: value and central-difference gradient per lattice point, computed once per point).
layout(points) in;
layout(triangle_strip, max_vertices = MAX_VERTICES) out;

flat in uint vertex_cell[];
uniform sampler3D field_texture;
uniform ivec3 lattice_points;
uniform vec3 lattice_origin;
uniform float lattice_spacing;

vec4 field_at(ivec3 p) { return texelFetch(field_texture, p, 0); }

void main() {
  ivec3 cells = lattice_points - 1;
  int c = int(vertex_cell[0]);
  ivec3 base = ivec3(c % cells.x, (c / cells.x) % cells.y, c / (cells.x * cells.y));
  float f[8];
  vec3 g[8];
  for (int i = 0; i < 8; ++i) {
    vec4 t = field_at(base + ivec3(i & 1, (i >> 1) & 1, (i >> 2) & 1));
    f[i] = t.r;
    g[i] = t.gba;
  }
  int cube_case = cell_case(f);
  if (cube_case == 0 || cube_case == 255) return;
  emit_cell(cube_case, f, g, lattice_origin, base, lattice_spacing);
}
