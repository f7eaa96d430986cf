// GPU field pass, steps 3 and 5: the active cells (a sign change among the 8 corners) of one row
// of cells per invocation, x fastest. Without ACTIVE_CELLS_SCATTER it counts them (and adds the
// row's triangles to the draw command's counter); with it, it writes their linear indices
// i + cx (j + cy k) from the row's offset (the exclusive scan of the counts), so the list is in
// ascending order, as the CPU lists it.
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

uniform samplerBuffer value_texture;  // R32F over the value buffer (see field_value.comp)
layout(std430, binding = 4) buffer RowCells { uint row_cells[]; };  // counts, then offsets
layout(std430, binding = 5) writeonly buffer Cells { uint cells[]; };
layout(std430, binding = 6) readonly buffer TriangleCounts { uint triangle_count[256]; };
layout(std430, binding = 7) buffer DrawCommand {
  uint vertex_count;  // glDrawArraysIndirect's command: the active cells as points
  uint instance_count;
  uint first_vertex;
  uint base_instance;
  uint triangles;
};

uniform ivec3 lattice_points;
uniform float iso_level;

int inside(int i, int j, int k) {
  float v = texelFetch(value_texture, i + lattice_points.x * (j + lattice_points.y * k)).r;
  return v >= iso_level ? 1 : 0;
}

// Corners 0, 2, 4, 6 (x = i) or 1, 3, 5, 7 (x = i + 1) of the cells at column i: 4 bits.
int column(int i, int j, int k) {
  return inside(i, j, k) | inside(i, j + 1, k) << 1 | inside(i, j, k + 1) << 2 | inside(i, j + 1, k + 1) << 3;
}

int spread(int c) { return (c & 1) | (c & 2) << 1 | (c & 4) << 2 | (c & 8) << 3; }

void main() {
  ivec3 cells_per_axis = lattice_points - 1;
  uint row = gl_GlobalInvocationID.x;
  if (row >= uint(cells_per_axis.y * cells_per_axis.z)) return;
  int j = int(row) % cells_per_axis.y;
  int k = int(row) / cells_per_axis.y;
  uint first_cell = row * uint(cells_per_axis.x);
#ifdef ACTIVE_CELLS_SCATTER
  uint out_at = row_cells[row];
#else
  uint count = 0u;
  uint row_triangles = 0u;
#endif
  int low = spread(column(0, j, k));
  for (int i = 0; i < cells_per_axis.x; ++i) {
    int high = spread(column(i + 1, j, k));
    int cube_case = low | high << 1;
    if (cube_case != 0 && cube_case != 255) {
#ifdef ACTIVE_CELLS_SCATTER
      cells[out_at++] = first_cell + uint(i);
#else
      ++count;
      row_triangles += triangle_count[cube_case];
#endif
    }
    low = high;
  }
#ifndef ACTIVE_CELLS_SCATTER
  row_cells[row] = count;
  if (row_triangles > 0u) atomicAdd(triangles, row_triangles);
#endif
}
