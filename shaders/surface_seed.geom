// Seed pipeline (the report's single pass): for each corner of its cell the geometry shader sums
// the field of every particle in the metaball texture; no lattice, no skipping of empty space.
layout(points) in;
layout(triangle_strip, max_vertices = MAX_VERTICES) out;

flat in uint vertex_cell[];
uniform sampler2D metaball_texture;  // RGBA32F (x, y, z, radius) or RGBA16 UNORM (q16)
uniform int metaball_count;
uniform int metaball_width;
uniform bool metaball_q16;
uniform vec3 q16_box_min;
uniform vec3 q16_box_size;
uniform float q16_radius_scale;
uniform ivec3 grid_cells;
uniform vec3 grid_origin;
uniform float grid_spacing;

vec4 metaball(int i) {
  vec4 t = texelFetch(metaball_texture, ivec2(i % metaball_width, i / metaball_width), 0);
  if (metaball_q16) return vec4(q16_box_min + t.xyz * q16_box_size, t.w * q16_radius_scale);
  return t;
}

void main() {
  int c = int(vertex_cell[0]);
  ivec3 base = ivec3(c % grid_cells.x, (c / grid_cells.x) % grid_cells.y, c / (grid_cells.x * grid_cells.y));
  float f[8];
  vec3 g[8];
  vec3 x[8];
  bool boundary[8];
  for (int i = 0; i < 8; ++i) {
    ivec3 p = base + ivec3(i & 1, (i >> 1) & 1, (i >> 2) & 1);
    f[i] = 0.0;
    g[i] = vec3(0.0);
    x[i] = grid_origin + vec3(p) * grid_spacing;
    // The outer layer of the grid is outside, so the surface closes at the domain's faces.
    boundary[i] = any(equal(p, ivec3(0))) || any(equal(p, grid_cells));
  }
  // Balls in the outer loop: llvmpipe caps the iterations of a shader's loops (65535 in
  // total), so the corner loop stays inside, where it is unrolled.
  for (int m = 0; m < metaball_count; ++m) {
    vec4 ball = metaball(m);
    for (int i = 0; i < 8; ++i) add_field(x[i] - ball.xyz, ball.w, f[i], g[i]);
  }
  for (int i = 0; i < 8; ++i) {
    if (boundary[i]) {
      f[i] = 0.0;
      g[i] = vec3(0.0);
    }
  }
  int cube_case = cell_case(f);
  if (cube_case == 0 || cube_case == 255) return;
  emit_cell(cube_case, f, g, grid_origin, base, grid_spacing);
}
