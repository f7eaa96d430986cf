// Marching cubes for one cell, shared by the geometry shaders and the compute shader. The table is
// common/surface/marching_cubes_table.hpp packed as one RG32UI texel per case (256 x 1): edge k
// is nibble k of x (k < 8) or of y (k >= 8), the triangle count is y >> 28. Edge interpolation
// and normals match common/surface/marching_cubes.cpp.
uniform usampler2D triangle_table;
uniform float iso_level;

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

// The case's packed edge list (see above).
uvec2 case_edges(int cube_case) { return texelFetch(triangle_table, ivec2(cube_case, 0), 0).rg; }
// Three per triangle.
int edge_count(uvec2 row) { return 3 * int(row.y >> 28u); }
int edge_at(uvec2 row, int k) { return int(((k < 8 ? row.x : row.y) >> uint(4 * (k & 7))) & 15u); }

// The surface vertex on edge e of the cell at `base`: corner_position(i) = cell_origin +
// (base + corner_offset(i)) * spacing; the normal is the interpolated gradient, negated (outward).
void edge_vertex(int e, float f[8], vec3 g[8], vec3 cell_origin, ivec3 base, float spacing,
                 out vec3 position, out vec3 normal) {
  int a = kEdgeCorners[e].x;
  int b = kEdgeCorners[e].y;
  float s = (iso_level - f[a]) / (f[b] - f[a]);
  vec3 pa = cell_origin + (vec3(base) + corner_offset(a)) * spacing;
  vec3 pb = cell_origin + (vec3(base) + corner_offset(b)) * spacing;
  position = pa + s * (pb - pa);
  vec3 n = -(g[a] + s * (g[b] - g[a]));
  float len = length(n);
  normal = len > 0.0 ? n / len : vec3(0.0);
}
