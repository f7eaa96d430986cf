// Screen-space fluid: the eye-space ray through a pixel and where it meets a particle's sphere.
uniform mat4 inverse_projection;

// What the depth target holds where no sphere was drawn (cleared to it; blended with MIN).
const float kNoFluid = 1e30;
bool is_fluid(float eye_depth) { return eye_depth > 0.0 && eye_depth < 1e29; }
uniform vec2 viewport_size;

// Unit direction from the eye through pixel coordinate `frag` (window coordinates).
vec3 eye_ray(vec2 frag) {
  vec2 ndc = frag / viewport_size * 2.0 - 1.0;
  vec4 e = inverse_projection * vec4(ndc, -1.0, 1.0);
  return normalize(e.xyz / e.w);
}

// The distances along `dir` where the ray from the eye enters and leaves the sphere; false when
// it misses.
bool hit_sphere(vec3 dir, vec3 centre, float radius, out float enter, out float leave) {
  float b = dot(dir, centre);
  float c = dot(centre, centre) - radius * radius;
  float disc = b * b - c;
  if (disc < 0.0) return false;
  float s = sqrt(disc);
  enter = b - s;
  leave = b + s;
  return true;
}
