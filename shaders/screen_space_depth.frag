// Screen-space fluid, depth pass: the nearest sphere surface per pixel, exact (ray against
// sphere), as the eye-space distance along -z and as the depth buffer's value.
in vec3 eye_centre;
in float sphere_radius;
uniform mat4 projection;
out float eye_depth;

void main() {
  vec3 dir = eye_ray(gl_FragCoord.xy);
  float enter, leave;
  if (!hit_sphere(dir, eye_centre, sphere_radius, enter, leave)) discard;
  vec3 hit = enter * dir;
  eye_depth = -hit.z;
  vec4 clip = projection * vec4(hit, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
}
