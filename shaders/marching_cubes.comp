// Accelerated pipeline, compute stage: marching cubes of the active cells into a vertex buffer
// (position, normal: six floats per vertex), each cell's triangles at the place the CPU's prefix
// sum gave it, so the buffer holds the same triangles in the same order as the geometry shader
// emits. Runs once per frame or settings change, not once per draw, and in llvmpipe on every core
// (its geometry stage runs on the calling thread alone).
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer ActiveCells { uint active_cells[]; };
layout(std430, binding = 1) readonly buffer FirstVertices { uint first_vertex[]; };
layout(std430, binding = 2) writeonly buffer Vertices { vec2 vertices[]; };  // 3 per vertex

uniform uint cell_count;
uniform uint vertex_capacity;
uniform sampler3D field_texture;
uniform ivec3 lattice_points;
uniform vec3 lattice_origin;
uniform float lattice_spacing;

void main() {
  uint id = gl_GlobalInvocationID.x;
  if (id >= cell_count) return;
  ivec3 cells = lattice_points - 1;
  int c = int(active_cells[id]);
  ivec3 base = ivec3(c % cells.x, (c / cells.x) % cells.y, c / (cells.x * cells.y));
  float f[8];
  vec3 g[8];
  for (int i = 0; i < 8; ++i) {
    vec4 t = texelFetch(field_texture, base + ivec3(i & 1, (i >> 1) & 1, (i >> 2) & 1), 0);
    f[i] = t.r;
    g[i] = t.gba;
  }
  int cube_case = cell_case(f);
  uvec2 row = case_edges(cube_case);
  int edges = cube_case == 0 || cube_case == 255 ? 0 : edge_count(row);
  uint first = first_vertex[id];
  if (first + uint(edges) > vertex_capacity) return;  // never: the capacity is the CPU's count
  for (int k = 0; k < edges; ++k) {
    vec3 position, normal;
    edge_vertex(edge_at(row, k), f, g, lattice_origin, base, lattice_spacing, position, normal);
    uint at = 3u * (first + uint(k));
    vertices[at] = position.xy;
    vertices[at + 1u] = vec2(position.z, normal.x);
    vertices[at + 2u] = normal.yz;
  }
}
