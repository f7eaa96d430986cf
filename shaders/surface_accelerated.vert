// Accelerated pipeline: one point per active cell, its linear index as the attribute.
layout(location = 0) in uint cell_index;
flat out uint vertex_cell;
void main() { vertex_cell = cell_index; }
