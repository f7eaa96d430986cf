// The domain box outline: 24 line endpoints from the box's min and max.
uniform vec3 box_min;
uniform vec3 box_max;
uniform mat4 view_projection;
const ivec2 kEdges[12] = ivec2[12](ivec2(0, 1), ivec2(2, 3), ivec2(4, 5), ivec2(6, 7), ivec2(0, 2), ivec2(1, 3),
                                    ivec2(4, 6), ivec2(5, 7), ivec2(0, 4), ivec2(1, 5), ivec2(2, 6), ivec2(3, 7));
void main() {
  ivec2 e = kEdges[gl_VertexID / 2];
  int c = (gl_VertexID % 2 == 0) ? e.x : e.y;
  vec3 t = vec3(float(c & 1), float((c >> 1) & 1), float((c >> 2) & 1));
  gl_Position = view_projection * vec4(mix(box_min, box_max, t), 1.0);
}
