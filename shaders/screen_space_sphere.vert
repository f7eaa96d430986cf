// Screen-space fluid, particle passes: one point per particle, sized to cover the sphere's
// projection; the fragment shaders intersect each pixel's ray with the sphere exactly.
uniform sampler2D metaball_texture;  // RGBA32F (x, y, z, radius) or RGBA16 UNORM (q16)
uniform int metaball_width;
uniform bool metaball_q16;
uniform vec3 q16_box_min;
uniform vec3 q16_box_size;
uniform float q16_radius_scale;
uniform mat4 view;
uniform mat4 projection;
uniform float viewport_height;
uniform float radius_scale;  // drawn radius / the frame's particle radius

out vec3 eye_centre;
out float sphere_radius;

void main() {
  int i = gl_VertexID;
  vec4 t = texelFetch(metaball_texture, ivec2(i % metaball_width, i / metaball_width), 0);
  vec4 p = metaball_q16 ? vec4(q16_box_min + t.xyz * q16_box_size, t.w * q16_radius_scale) : t;
  eye_centre = (view * vec4(p.xyz, 1.0)).xyz;
  sphere_radius = p.w * radius_scale;
  gl_Position = projection * vec4(eye_centre, 1.0);
  // The sphere's projected diameter in pixels, with a margin for the perspective's stretching
  // away from the centre (the fragment shader discards what the sphere does not cover).
  float distance = max(-eye_centre.z, 1e-4);
  gl_PointSize = 1.25 * viewport_height * projection[1][1] * sphere_radius / distance + 2.0;
  if (-eye_centre.z <= sphere_radius) gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // the camera is inside: skip
}
