// Marching cubes for one cell, shared by both geometry shaders. The table is
// common/surface/marching_cubes_table.hpp uploaded as an R32I texture (37 x 256, -1 terminated).
// Edge interpolation and normals match common/surface/marching_cubes.cpp.
uniform isampler2D triangle_table;
uniform mat4 view_projection;
uniform float iso_level;

out vec3 world_position;
out vec3 world_normal;

const ivec2 kEdgeCorners[12] = ivec2[12](
    ivec2(0, 1), ivec2(2, 3), ivec2(4, 5), ivec2(6, 7),
    ivec2(0, 2), ivec2(1, 3), ivec2(4, 6), ivec2(5, 7),
    ivec2(0, 4), ivec2(1, 5), ivec2(2, 6), ivec2(3, 7));

vec3 corner_offset(int c) { return vec3(float(c & 1), float((c >> 1) & 1), float((c >> 2) & 1)); }

int cell_case(float f[8]) {
  int c = 0;
  for (int i = 0; i < 8; ++i) {
    if (f[i] >= iso_level) c |= 1 << i;
  }
  return c;
}

// Emits the cell's triangles; corner_position(i) = origin + (base + corner_offset(i)) * spacing.
void emit_cell(int cube_case, float f[8], vec3 g[8], vec3 cell_origin, ivec3 base, float spacing) {
  for (int t = 0; t < 36; t += 3) {
    if (texelFetch(triangle_table, ivec2(t, cube_case), 0).r < 0) break;
    for (int v = 0; v < 3; ++v) {
      int e = texelFetch(triangle_table, ivec2(t + v, cube_case), 0).r;
      int a = kEdgeCorners[e].x;
      int b = kEdgeCorners[e].y;
      float s = (iso_level - f[a]) / (f[b] - f[a]);
      vec3 pa = cell_origin + (vec3(base) + corner_offset(a)) * spacing;
      vec3 pb = cell_origin + (vec3(base) + corner_offset(b)) * spacing;
      world_position = pa + s * (pb - pa);
      vec3 n = -(g[a] + s * (g[b] - g[a]));
      float len = length(n);
      world_normal = len > 0.0 ? n / len : vec3(0.0);
      gl_Position = view_projection * vec4(world_position, 1.0);
      EmitVertex();
    }
    EndPrimitive();
  }
}
