// Seed pipeline: one point per cell of the whole grid (no attributes; the cell is gl_VertexID).
flat out uint vertex_cell;
void main() { vertex_cell = uint(gl_VertexID); }
