// Screen-space fluid, particle passes on the GL: for each pixel a sphere covers, its ray meets the
// sphere exactly. Drawn twice with one output enabled each: the nearest surface's eye-space depth
// (with the depth test: the depth buffer gets the hit's depth) and the fluid's volume along the
// ray (no depth test, blended ADD). Each
// particle stands for its share of the fluid, a cube of the particle spacing, not for the
// sphere it is drawn as: its chord is scaled by that volume over the sphere's, so a slab of
// depth D gives D whatever the drawn radius.
in vec3 eye_centre;
in float sphere_radius;
uniform float volume_ratio;  // particle volume / drawn sphere volume
uniform mat4 projection;
layout(location = 0) out float eye_depth;
layout(location = 1) out float thickness;

void main() {
  vec3 dir = eye_ray(gl_FragCoord.xy);
  float enter, leave;
  if (!hit_sphere(dir, eye_centre, sphere_radius, enter, leave)) discard;
  vec3 hit = enter * dir;
  eye_depth = -hit.z;
  vec4 clip = projection * vec4(hit, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
  thickness = (leave - enter) * volume_ratio;
}
