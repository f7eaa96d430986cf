// Screen-space fluid, thickness pass (added up): the fluid's volume along each pixel's ray.
// Each particle stands for its share of the fluid, a cube of the particle spacing, not for the
// sphere it is drawn as: the chord is scaled by that volume over the sphere's, so a slab of
// depth D gives D whatever the drawn radius.
in vec3 eye_centre;
in float sphere_radius;
uniform float volume_ratio;  // particle volume / drawn sphere volume
out float thickness;

void main() {
  vec3 dir = eye_ray(gl_FragCoord.xy);
  float enter, leave;
  if (!hit_sphere(dir, eye_centre, sphere_radius, enter, leave)) discard;
  thickness = (leave - enter) * volume_ratio;
}
