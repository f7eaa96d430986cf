// GPU field pass, step 4: exclusive prefix sum of the rows' active-cell counts, in place, by one
// work group (each invocation sums a contiguous chunk, the group scans the chunk sums in shared
// memory, each invocation writes its chunk's offsets); the total becomes the draw's vertex count.
layout(local_size_x = 256, local_size_y = 1, local_size_z = 1) in;

layout(std430, binding = 4) buffer RowCells { uint row_cells[]; };
layout(std430, binding = 7) buffer DrawCommand {
  uint vertex_count;
  uint instance_count;
  uint first_vertex;
  uint base_instance;
  uint triangles;
};

uniform uint rows;

shared uint chunk_sums[256];

void main() {
  uint t = gl_LocalInvocationID.x;
  uint chunk = (rows + 255u) / 256u;
  uint begin = min(rows, t * chunk);
  uint end = min(rows, begin + chunk);
  uint sum = 0u;
  for (uint r = begin; r < end; ++r) sum += row_cells[r];
  chunk_sums[t] = sum;
  barrier();
  for (uint offset = 1u; offset < 256u; offset <<= 1) {  // Hillis & Steele (1986), inclusive
    uint before = t >= offset ? chunk_sums[t - offset] : 0u;
    barrier();
    chunk_sums[t] += before;
    barrier();
  }
  uint running = chunk_sums[t] - sum;
  for (uint r = begin; r < end; ++r) {
    uint c = row_cells[r];
    row_cells[r] = running;
    running += c;
  }
  if (t == 255u) vertex_count = chunk_sums[255];
}
