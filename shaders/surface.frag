// Phong shading (Phong 1975, "Illumination for computer generated pictures") with a material.
in vec3 world_position;
in vec3 world_normal;
out vec4 frag_colour;

uniform vec3 camera_position;
uniform vec3 light_direction;  // towards the light, world space, unit
uniform vec3 material_colour;
uniform float material_ambient;
uniform float material_specular;
uniform float material_shininess;
uniform float reflectivity;  // Schlick's R0; 0: no reflection
uniform bool wireframe;

// The environment a reflective fluid mirrors: a sky gradient over a dim ground (world y up).
vec3 sky_colour(vec3 d) {
  float up = clamp(d.y, -1.0, 1.0);
  vec3 ground = vec3(0.22, 0.21, 0.20);
  vec3 horizon = vec3(0.78, 0.84, 0.92);
  vec3 zenith = vec3(0.30, 0.50, 0.85);
  return up < 0.0 ? mix(horizon, ground, min(1.0, -up * 4.0)) : mix(horizon, zenith, sqrt(up));
}

void main() {
  if (wireframe) {
    frag_colour = vec4(0.9, 0.95, 1.0, 1.0);
    return;
  }
  vec3 n = normalize(world_normal);
  vec3 v = normalize(camera_position - world_position);
  if (dot(n, v) < 0.0) n = -n;
  vec3 l = normalize(light_direction);
  float diffuse = max(dot(n, l), 0.0);
  vec3 r = reflect(-l, n);
  float specular = diffuse > 0.0 ? pow(max(dot(r, v), 0.0), material_shininess) : 0.0;
  vec3 colour = material_colour * (material_ambient + (1.0 - material_ambient) * diffuse);
  if (reflectivity > 0.0) {
    // Schlick's Fresnel: R0 at normal incidence, all of it at grazing angles.
    float fresnel = reflectivity + (1.0 - reflectivity) * pow(1.0 - max(dot(n, v), 0.0), 5.0);
    colour = mix(colour, sky_colour(reflect(-v, n)), fresnel);
  }
  frag_colour = vec4(colour + vec3(material_specular * specular), 1.0);
}
