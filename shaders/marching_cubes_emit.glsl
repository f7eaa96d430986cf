// The geometry shaders' output: every triangle of a cell as its own strip of three vertices.
uniform mat4 view_projection;

out vec3 world_position;
out vec3 world_normal;

void emit_cell(int cube_case, float f[8], vec3 g[8], vec3 cell_origin, ivec3 base, float spacing) {
  uvec2 row = case_edges(cube_case);
  int edges = edge_count(row);
  for (int t = 0; t < edges; t += 3) {
    for (int v = 0; v < 3; ++v) {
      edge_vertex(edge_at(row, t + v), f, g, cell_origin, base, spacing, world_position, world_normal);
      gl_Position = view_projection * vec4(world_position, 1.0);
      EmitVertex();
    }
    EndPrimitive();
  }
}
