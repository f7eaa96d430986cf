// GPU field pass, step 1 (client/render/compute_field.cpp): the field value at every lattice
// point, gathered from the balls of its bin. A bin is a segment of FIELD_SEGMENT points of one
// lattice row (j, k); the CPU lists in it, in ascending order, the balls whose support reaches
// that row inside the segment — the balls FieldLattice::sample splats onto the row, in the order
// it adds them — so each point's sum has the CPU's terms in the CPU's order and rounds the same.
// The outermost layer is zero (the surface closes at the lattice's faces), as on the CPU.
layout(local_size_x = FIELD_SEGMENT, local_size_y = FIELD_ROWS_PER_GROUP, local_size_z = 1) in;

// Read through buffer textures, not SSBOs: llvmpipe fetches texels for 8 lanes at once but loads
// SSBO words lane by lane (measured: docs/performance/render.md).
uniform samplerBuffer ball_texture;       // RGBA32F: x, y, z, a
uniform usamplerBuffer bin_start_texture;  // R32UI: bins + 1
uniform usamplerBuffer bin_ball_texture;   // R32UI: ball indices, bin after bin
layout(std430, binding = 3) writeonly buffer Values { float values[]; };

uniform ivec3 lattice_points;
uniform vec3 lattice_origin;
uniform float lattice_spacing;
uniform int segments_per_row;

void main() {
  ivec3 p = ivec3(gl_GlobalInvocationID);
  if (any(greaterThanEqual(p, lattice_points))) return;
  uint at = uint(p.x) + uint(lattice_points.x) * (uint(p.y) + uint(lattice_points.y) * uint(p.z));
  if (any(equal(p, ivec3(0))) || any(equal(p, lattice_points - 1))) {
    values[at] = 0.0;
    return;
  }
  float h = lattice_spacing;
  // The CPU's expressions: origin + index * spacing - centre, then dx^2 + (dy^2 + dz^2).
  precise float x = lattice_origin.x + float(p.x) * h;
  precise float y = lattice_origin.y + float(p.y) * h;
  precise float z = lattice_origin.z + float(p.z) * h;
  uint bin = uint(p.x / FIELD_SEGMENT) + uint(segments_per_row) * (uint(p.y) + uint(lattice_points.y) * uint(p.z));
  uint end = texelFetch(bin_start_texture, int(bin + 1u)).r;
  precise float sum = 0.0;
  for (uint n = texelFetch(bin_start_texture, int(bin)).r; n < end; ++n) {
    vec4 b = texelFetch(ball_texture, int(texelFetch(bin_ball_texture, int(n)).r));
    // The ball's points along the row, as splat_plane computes them.
    precise float r = field_support_scale * b.w;
    precise float lo = (b.x - r - lattice_origin.x) / h;
    precise float hi = (b.x + r - lattice_origin.x) / h;
    if (p.x < int(ceil(lo)) || p.x > int(floor(hi))) continue;
    precise float dx = x - b.x;
    precise float dy = y - b.y;
    precise float dz = z - b.z;
    precise float dyz2 = dy * dy + dz * dz;
    precise float d2 = dx * dx + dyz2;
    sum += field_value(d2, b.w);
  }
  values[at] = sum;
}
